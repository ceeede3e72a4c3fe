// Every finding of the fuzzers, by name: its input (corpus/<harness>/regression-*) and the clear
// error it gives now. The corpus replay (fuzz.<harness>) runs the same inputs through the harness.
#include "config/params.hpp"
#include "report/compare.hpp"
#include "testbench/faults.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <string>

namespace {

std::string corpus_file(const std::string& harness, const std::string& name) {
    return std::string(LNT_SOURCE_DIR) + "/testbenches/fuzz/corpus/" + harness + "/" + name;
}

std::string contents(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    EXPECT_TRUE(in) << path;
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The message of the exception E `f` throws; fails the test when it throws none.
template <class E>
std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    }
    ADD_FAILURE() << "no error";
    return "";
}

void expect_in(const std::string& msg, const std::string& part) {
    EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
}

} // namespace

// std::regex recursed once or more a character: a 60,000-character spec overflowed the stack
// (lnt-sim run --inject ...: segmentation fault).
TEST(inject, a_60000_character_spec_is_an_error_not_a_stack_overflow) {
    const std::string spec = contents(corpus_file("inject", "regression-a-60000-character-spec"));
    ASSERT_EQ(spec.size(), 60006u);
    const std::string msg =
        error_of<lnt::config::error>([&] { lnt::testbench::parse_fault(spec); });
    expect_in(msg, "--inject fsl:aaaa");
    expect_in(msg, "longer than 256 characters");
    EXPECT_LT(msg.size(), 300u); // the spec is not echoed whole
}

// A NUL byte in a key (or a UTF-16 file, one in every other byte) cut the message at the key:
// "lnt-sim: error: parameter key 'icy", naming neither the file nor the line.
TEST(config_file, a_nul_byte_is_an_error_naming_file_and_line) {
    const std::string path = corpus_file("config_file", "regression-nul-byte-in-a-key.cfg");
    lnt::config::registry reg;
    const std::string msg = error_of<lnt::config::error>([&] { reg.load_file(path); });
    expect_in(msg, path + ":1: a NUL byte");
}
