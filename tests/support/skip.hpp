// Skipping a doctest case at run time, reported as Skipped by CTest.
//
// doctest 2.4 can skip a case only by decorator (known before the run), not
// from inside the case when, say, a real data file turns out to be absent.
// SHAPESAC_SKIP(why) records the reason and returns from the case; when the
// case ends without a failed assertion or exception, a listener prints one
// line "SHAPESAC-SKIP: <why>" on stdout, and CTest (tests/CMakeLists.txt:
// SKIP_REGULAR_EXPRESSION "SHAPESAC-SKIP:" on every discovered case) reports
// the case as skipped. A case that failed before it asked to skip prints no
// marker, so it still fails. Run directly (./shapesac_tests), a skipped case
// counts as passed in doctest's summary, with a MESSAGE and the marker line.
//
//     TEST_CASE("reads the frame") {
//         if (!tool_installed()) SHAPESAC_SKIP("pcl_convert_pcd_ascii_binary is not installed");
//         ...
//     }
//
// From a helper function (where `return` would only leave the helper), call
// shapesac::test::skip_case(why) and return from the case yourself.
#pragma once

#include <doctest/doctest.h>

#include <iostream>
#include <sstream>
#include <string>

namespace shapesac::test {

/// The marker CTest looks for (SKIP_REGULAR_EXPRESSION).
inline constexpr const char* kSkipMarker = "SHAPESAC-SKIP:";

namespace detail {
struct SkipState {
    bool requested = false;
    std::string why;
};
inline SkipState& skip_state() {
    static SkipState state;
    return state;
}

/// Prints the marker at the end of a case that asked to skip and did not fail.
struct SkipListener : doctest::IReporter {
    explicit SkipListener(const doctest::ContextOptions&) {}
    void report_query(const doctest::QueryData&) override {}
    void test_run_start() override {}
    void test_run_end(const doctest::TestRunStats&) override {}
    void test_case_start(const doctest::TestCaseData&) override { skip_state() = SkipState{}; }
    void test_case_reenter(const doctest::TestCaseData&) override {}
    void test_case_end(const doctest::CurrentTestCaseStats& stats) override {
        SkipState& s = skip_state();
        if (s.requested && stats.failure_flags == 0 && stats.numAssertsFailedCurrentTest == 0)
            std::cout << kSkipMarker << ' ' << s.why << std::endl;
        s = SkipState{};
    }
    void test_case_exception(const doctest::TestCaseException&) override {}
    void subcase_start(const doctest::SubcaseSignature&) override {}
    void subcase_end() override {}
    void log_assert(const doctest::AssertData&) override {}
    void log_message(const doctest::MessageData&) override {}
    void test_case_skipped(const doctest::TestCaseData&) override {}
};
}  // namespace detail

/// Marks the running case skipped (the caller returns from the case).
inline void skip_case(const std::string& why) {
    detail::SkipState& s = detail::skip_state();
    s.requested = true;
    s.why = why;
    MESSAGE("skipped: " << why);
}

}  // namespace shapesac::test

// Registered from every translation unit that includes this header; doctest
// keys listeners by name, so the registrations collapse into one.
DOCTEST_REGISTER_LISTENER("shapesac_skip", 1, ::shapesac::test::detail::SkipListener);

/// Skips the rest of the doctest case: `why` is streamed (`"no file " << path`).
#define SHAPESAC_SKIP(why)                                     \
    do {                                                       \
        std::ostringstream shapesac_skip_why_;                 \
        shapesac_skip_why_ << why;                             \
        ::shapesac::test::skip_case(shapesac_skip_why_.str()); \
        return;                                                \
    } while (false)
