// An ASan build's SystemC programs throw without AddressSanitizer reports: the probe (every
// executable of that build links cmake/asan/systemc_fiber_stacks.cpp) throws after a thread
// terminated, on the main stack and on another thread's, with every report sent to a fresh
// directory that must stay empty.
#include "support/run_process.hpp"
#include "support/temp_dir.hpp"

#include <filesystem>
#include <gtest/gtest.h>
#include <string>

namespace {

void expect_clean_run(const std::string& mode) {
    const lnt::test::temp_dir logs("lnt_asan_logs");
    const std::string env =
        "SC_COPYRIGHT_MESSAGE=DISABLE ASAN_OPTIONS=detect_leaks=0:log_path=" +
        lnt::test::shell_quote(logs / "asan") +
        " UBSAN_OPTIONS=halt_on_error=1:log_path=" + lnt::test::shell_quote(logs / "ubsan");
    const lnt::test::command_result r = lnt::test::run_command(FIBER_STACKS_PROBE, {mode}, env);
    EXPECT_EQ(r.code, 0) << lnt::test::describe(r);
    EXPECT_EQ(r.out, "caught on " + mode + "\n") << lnt::test::describe(r);
    for (const auto& report : std::filesystem::directory_iterator(logs.path()))
        ADD_FAILURE() << report.path().string() << ":\n"
                      << lnt::test::read_file(report.path().string());
}

} // namespace

TEST(FiberStacks, ThrowOnMainStackAfterThreadTerminated) {
    expect_clean_run("main");
}

TEST(FiberStacks, ThrowOnThreadEnteredFromTerminatedOne) {
    expect_clean_run("thread");
}
