// An ASan build's SystemC programs throw without AddressSanitizer reports: the probe (every
// executable of that build links cmake/asan/systemc_fiber_stacks.cpp) throws after a thread
// terminated, on the main stack and on another thread's (one that had run before, and one that
// had not), with every report sent to a fresh directory that must stay empty, and checks that
// ASan believes the code on the stack it is on.
#include "support/run_process.hpp"
#include "support/temp_dir.hpp"

#include <csignal>
#include <filesystem>
#include <gtest/gtest.h>
#include <string>

namespace {

// The probe's run; every sanitizer report it made is a failure.
lnt::test::command_result run_probe(const std::string& mode) {
    const lnt::test::temp_dir logs("lnt_asan_logs");
    const std::string env =
        "SC_COPYRIGHT_MESSAGE=DISABLE ASAN_OPTIONS=detect_leaks=0:log_path=" +
        lnt::test::shell_quote(logs / "asan") +
        " UBSAN_OPTIONS=halt_on_error=1:log_path=" + lnt::test::shell_quote(logs / "ubsan");
    const lnt::test::command_result r = lnt::test::run_command(FIBER_STACKS_PROBE, {mode}, env);
    for (const auto& report : std::filesystem::directory_iterator(logs.path()))
        ADD_FAILURE() << report.path().string() << ":\n"
                      << lnt::test::read_file(report.path().string());
    return r;
}

void expect_caught(const std::string& mode) {
    const lnt::test::command_result r = run_probe(mode);
    EXPECT_EQ(r.code, 0) << lnt::test::describe(r);
    EXPECT_EQ(r.out, "caught on " + mode + "\n") << lnt::test::describe(r);
}

} // namespace

TEST(FiberStacks, ThrowOnMainStackAfterThreadTerminated) {
    expect_caught("main");
}

TEST(FiberStacks, ThrowOnThreadEnteredFromTerminatedOne) {
    expect_caught("thread");
}

// A stack no switch was ever announced to: systemc_fiber_stacks.cpp knows it from its creation.
TEST(FiberStacks, ThrowOnThreadFirstEnteredFromTerminatedOne) {
    expect_caught("first_entry");
}

// systemc_fiber_stacks.cpp records 3,072 stacks (its max_stacks); one more stops the program
// with a message naming the limit, rather than leave ASan on a stack it was never told of.
TEST(FiberStacks, AsManyStacksAsRecorded) {
    const lnt::test::command_result r = run_probe("stacks=3072");
    EXPECT_EQ(r.code, 0) << lnt::test::describe(r);
    EXPECT_EQ(r.out, "ran\n") << lnt::test::describe(r);
}

TEST(FiberStacks, OneStackMoreStopsSayingSo) {
    const lnt::test::command_result r = run_probe("stacks=3073");
    EXPECT_EQ(r.code, 128 + SIGABRT) << lnt::test::describe(r);
    EXPECT_NE(r.err.find("more distinct SystemC coroutine stacks than max_stacks"),
              std::string::npos)
        << lnt::test::describe(r);
}
