// shapesac/kernels/target.hpp — which instruction set the kernels run on.
//
// The library is header-only and most builds (Debian's and ROS's packages,
// CMake's defaults) target baseline x86-64, so the compiler sees SSE2 only.
// The hot kernels therefore carry AVX2 and AVX-512 versions compiled with
// `target` attributes and pick one at run time from the CPU's features
// (resolved once). `force_target()` or the environment variable
// SHAPESAC_KERNEL_TARGET (scalar, sse2, avx2, avx512) pins one, so that a
// test can check every target the CPU has against the scalar reference.
//
// Every version does the same float operations in the same order as the
// scalar reference, and none may fuse a multiply and an add: AVX-512 implies
// FMA, and g++ contracts a*b + c (even written as intrinsics) wherever FMA is
// enabled, so the versions also switch contraction off. Results are
// therefore identical across targets and compile flags.
#pragma once

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__)) && defined(__SSE2__)
#define SHAPESAC_KERNELS_X86 1
#include <immintrin.h>
#else
#define SHAPESAC_KERNELS_X86 0
#endif

// Attributes of a dispatched version: its instruction set, and no FMA
// contraction (g++: the optimize attribute; clang contracts only within one
// source expression, which SHAPESAC_NO_CONTRACT switches off in the body).
// SHAPESAC_KERNEL_SCALAR marks a whole reference loop the same way. Only
// whole loops carry these: g++ does not inline a function whose optimize
// attribute differs from its caller's.
#if SHAPESAC_KERNELS_X86
#if defined(__clang__)
#define SHAPESAC_KERNEL_AVX2 __attribute__((target("avx2,popcnt")))
#define SHAPESAC_KERNEL_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,avx512dq,popcnt")))
#define SHAPESAC_NO_CONTRACT _Pragma("clang fp contract(off)")
#define SHAPESAC_KERNEL_SCALAR
#else
#define SHAPESAC_KERNEL_AVX2 __attribute__((target("avx2,popcnt"), optimize("fp-contract=off")))
#define SHAPESAC_KERNEL_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,avx512dq,popcnt"), optimize("fp-contract=off")))
#define SHAPESAC_NO_CONTRACT
#define SHAPESAC_KERNEL_SCALAR __attribute__((optimize("fp-contract=off")))
#endif
#else
#if defined(__clang__)
#define SHAPESAC_NO_CONTRACT _Pragma("clang fp contract(off)")
#define SHAPESAC_KERNEL_SCALAR
#elif defined(__GNUC__)
#define SHAPESAC_NO_CONTRACT
#define SHAPESAC_KERNEL_SCALAR __attribute__((optimize("fp-contract=off")))
#else
#define SHAPESAC_NO_CONTRACT
#define SHAPESAC_KERNEL_SCALAR
#endif
#endif

namespace shapesac::kernels {

/// Instruction sets a kernel may run on, in increasing order. `sse2` is what
/// a baseline x86-64 build compiles to; `scalar` is the plain reference loop.
enum class Target : int {
    Scalar = 0,
    Sse2 = 1,
    Avx2 = 2,
    Avx512 = 3,
    // The earlier spellings, kept for existing code (the strings of name() are unchanged).
    scalar [[deprecated("use Target::Scalar")]] = Scalar,
    sse2 [[deprecated("use Target::Sse2")]] = Sse2,
    avx2 [[deprecated("use Target::Avx2")]] = Avx2,
    avx512 [[deprecated("use Target::Avx512")]] = Avx512
};

inline const char* name(Target t) noexcept {
    switch (t) {
        case Target::Scalar: return "scalar";
        case Target::Sse2: return "sse2";
        case Target::Avx2: return "avx2";
        case Target::Avx512: return "avx512";
    }
    return "?";
}

/// Does this CPU (and this build) run `t`?
inline bool supported(Target t) noexcept {
    switch (t) {
        case Target::Scalar: return true;
#if SHAPESAC_KERNELS_X86
        case Target::Sse2: return true;
        case Target::Avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
        case Target::Avx512:
            return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
                   __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("popcnt");
#else
        default: return false;
#endif
    }
    return false;
}

/// The best target this CPU runs.
inline Target best_target() noexcept {
    for (const Target t : {Target::Avx512, Target::Avx2, Target::Sse2})
        if (supported(t)) return t;
    return Target::Scalar;
}

namespace detail {

/// SHAPESAC_KERNEL_TARGET's target if set, supported and known; else the best.
inline Target initial_target() noexcept {
    if (const char* env = std::getenv("SHAPESAC_KERNEL_TARGET")) {
        for (const Target t : {Target::Scalar, Target::Sse2, Target::Avx2, Target::Avx512})
            if (std::strcmp(env, name(t)) == 0 && supported(t)) return t;
    }
    return best_target();
}

inline std::atomic<int>& target_slot() noexcept {
    static std::atomic<int> slot{int(initial_target())};
    return slot;
}

}  // namespace detail

/// The target the dispatched kernels run on now.
inline Target active_target() noexcept { return Target(detail::target_slot().load(std::memory_order_relaxed)); }

/// Pins the kernels to `t` (for tests and benchmarks); returns false, and
/// changes nothing, where this CPU does not run it.
inline bool force_target(Target t) noexcept {
    if (!supported(t)) return false;
    detail::target_slot().store(int(t), std::memory_order_relaxed);
    return true;
}

}  // namespace shapesac::kernels
