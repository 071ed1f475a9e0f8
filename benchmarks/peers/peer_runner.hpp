// Runs one peer call in a child process under a wall-clock limit, so a peer
// that never stops (PCL's RRANSAC when no hypothesis passes its pre-test,
// LMedS at its full iteration cap on 10M points) is reported as timed out
// instead of hanging the run or being dropped.
//
// Time is the process CPU time of the call (all its threads), measured inside
// the child around the call alone: on this shared 2-core VM wall time also
// counts other jobs' slices, CPU time does not. Wall time is kept as a counter.
#pragma once

#include <benchmark/benchmark.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>
#include <utility>

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

namespace shapesac::peers {

inline double process_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

inline double wall_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// What one call hands back: its times and up to 8 named numbers (inliers,
/// the normal found, ...), plain data so it crosses a pipe as bytes.
struct Outcome {
    bool finished = false;
    bool timed_out = false;
    bool failed = false;
    double limit_s = 0.0;  ///< the limit it ran under (for the timed-out message)
    double cpu_s = 0.0;
    double wall_s = 0.0;
    std::array<double, 12> value{};
};

/// Wall-clock seconds a single peer call may take before it is killed (env
/// SHAPESAC_PEER_LIMIT_S, default 30: PCL's RANSAC needs about that on 10M
/// points of a loaded 2-core VM; what runs longer is reported as "> limit").
inline double peer_time_limit_s() {
    const char* s = std::getenv("SHAPESAC_PEER_LIMIT_S");
    const double v = s ? std::atof(s) : 30.0;
    return v > 0 ? v : 30.0;
}

/// Runs `call(values)` in a forked child; values is Outcome::value. `check`
/// runs after the clock stops (agreement measures that need the call's full
/// output, e.g. a normal per point, which cannot cross the pipe).
template <class Call, class Check>
Outcome run_limited(double limit_s, Call&& call, Check&& check) {
    Outcome out;
    out.limit_s = limit_s;
    int fd[2];
    if (pipe(fd) != 0) {
        out.failed = true;
        return out;
    }
    const pid_t pid = fork();
    if (pid < 0) {
        close(fd[0]);
        close(fd[1]);
        out.failed = true;
        return out;
    }
    if (pid == 0) {
        close(fd[0]);
        Outcome r;
        try {
            const double w0 = wall_seconds(), c0 = process_cpu_seconds();
            call(r.value);
            r.cpu_s = process_cpu_seconds() - c0;
            r.wall_s = wall_seconds() - w0;
            check(r.value);
            r.finished = true;
        } catch (...) {
            r.failed = true;
        }
        const ssize_t written = write(fd[1], &r, sizeof r);
        _exit(written == ssize_t(sizeof r) ? 0 : 1);
    }
    close(fd[1]);
    pollfd p{fd[0], POLLIN, 0};
    const int ready = poll(&p, 1, int(limit_s * 1000.0));
    if (ready <= 0) {
        kill(pid, SIGKILL);
        out.timed_out = true;
    } else if (read(fd[0], &out, sizeof out) != ssize_t(sizeof out)) {
        out = Outcome{};
        out.failed = true;
    }
    out.limit_s = limit_s;
    close(fd[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return out;
}

template <class Call>
Outcome run_limited(double limit_s, Call&& call) {
    return run_limited(limit_s, std::forward<Call>(call), [](auto&) {});
}

/// The same timing in this process (for our own rows: no fork, same clocks).
template <class Call>
Outcome run_here(Call&& call) {
    Outcome r;
    const double w0 = wall_seconds(), c0 = process_cpu_seconds();
    call(r.value);
    r.cpu_s = process_cpu_seconds() - c0;
    r.wall_s = wall_seconds() - w0;
    r.finished = true;
    return r;
}

/// Benchmark loop over `once()` (which returns an Outcome); the reported time
/// is the calls' CPU time (UseManualTime). A timed-out or failed call ends the
/// row with an error that names it, so the row stays in the table.
template <class Once, class Counters>
void measure(benchmark::State& state, Once&& once, Counters&& counters) {
    Outcome last;
    double wall = 0.0;
    for (auto _ : state) {
        last = once();
        if (last.timed_out) {
            state.SkipWithError(("timed out: still running after " + std::to_string(int(last.limit_s)) + " s wall, killed").c_str());
            return;
        }
        if (last.failed || !last.finished) {
            state.SkipWithError("the call failed (threw or crashed)");
            return;
        }
        state.SetIterationTime(last.cpu_s);
        wall += last.wall_s;
    }
    state.counters["wall_ms"] = 1e3 * wall / double(std::max<benchmark::IterationCount>(state.iterations(), 1));
    counters(state, last);
}

/// Repetitions per row: fewer for the big clouds (the peers take seconds there).
inline benchmark::IterationCount iterations_for(std::size_t points) {
    return points >= 5000000 ? 1 : points >= 500000 ? 2 : 5;
}

}  // namespace shapesac::peers
