// shapesac/core/scratch_buffer.hpp — grow-only scratch memory that is never
// zero-filled and is kept between calls.
//
// Why: a fresh page costs a fault in the kernel, and glibc gives the top of
// its heap back to the kernel whenever more than its trim threshold (128 KiB
// by default) of it is free. A function that allocates a few hundred KiB of
// scratch and frees it on return therefore page-faults the same memory again
// on every call, which can cost more than the work (a cylinder refit of a few
// thousand inliers). A buffer that keeps its capacity (per object, or per
// thread behind a one-shot function) pays those faults once.
#pragma once

#include <cstddef>
#include <memory>
#include <utility>

namespace shapesac::detail {

/// How much scratch memory a per-thread buffer keeps after a call: 16 MiB,
/// 700k points of 3 doubles. Beyond it the work per page dwarfs its fault.
inline constexpr std::size_t kKeptScratchBytes = std::size_t(16) << 20;

/// The same bound for a std::vector used as per-thread scratch.
template <class V>
void trim_vector(V& v, std::size_t max_bytes = kKeptScratchBytes) noexcept {
    if (v.capacity() * sizeof(typename V::value_type) > max_bytes) V().swap(v);
}

/// A grow-only buffer that is never zero-filled (std::vector::resize writes
/// every element once more, a whole memory sweep for scratch that is
/// overwritten anyway). Its contents are unspecified after get(n) grows it.
/// A copy starts empty (scratch holds nothing worth copying), so classes
/// that own one stay copyable.
template <class T>
class ScratchBuffer {
public:
    ScratchBuffer() = default;
    ScratchBuffer(const ScratchBuffer&) noexcept {}
    ScratchBuffer(ScratchBuffer&&) noexcept = default;
    ScratchBuffer& operator=(const ScratchBuffer&) noexcept { return *this; }
    ScratchBuffer& operator=(ScratchBuffer&&) noexcept = default;
    ~ScratchBuffer() = default;

    /// At least n elements (default-initialised when new: no fill).
    T* get(std::size_t n) {
        if (n > capacity_) {
            data_.reset(new T[n]);
            capacity_ = n;
        }
        return data_.get();
    }

    /// Exchanges the two buffers' memory (no copy).
    void swap(ScratchBuffer& other) noexcept {
        data_.swap(other.data_);
        std::swap(capacity_, other.capacity_);
    }

    std::size_t capacity() const noexcept { return capacity_; }

    /// Frees the memory when it is larger than max_bytes. A buffer that lives
    /// per thread keeps its memory between calls, but not without bound: one
    /// large input should not pin its scratch for the thread's lifetime.
    void trim(std::size_t max_bytes) noexcept {
        if (capacity_ * sizeof(T) > max_bytes) {
            data_.reset();
            capacity_ = 0;
        }
    }

private:
    std::unique_ptr<T[]> data_;
    std::size_t capacity_ = 0;
};

}  // namespace shapesac::detail
