#include "config/params.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

using lnt::config::error;
using lnt::config::registry;
using lnt::config::scope;

namespace {
std::string write_temp(const std::string& text) {
    char name[] = "/tmp/lnt-params-XXXXXX";
    const int fd = mkstemp(name);
    EXPECT_GE(fd, 0);
    std::ofstream(name) << text;
    return name;
}

std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const error& e) {
        return e.what();
    }
    return "";
}
} // namespace

TEST(params, default_when_unset_and_origin_recorded) {
    registry reg;
    EXPECT_EQ(reg.get_int("lnt.k", 3, 1, 8, "clusters"), 3);
    ASSERT_EQ(reg.declared().size(), 1u);
    EXPECT_EQ(reg.declared()[0].origin, "default");
    EXPECT_NO_THROW(reg.check_all_used());
}

TEST(params, file_then_override_later_wins) {
    const std::string path = write_temp("# comment\nlnt.k = 4   # trailing\n\nv1.pu1.pipeline=3\n");
    registry reg;
    reg.load_file(path);
    reg.set_override("lnt.k=5");
    EXPECT_EQ(reg.get_int("lnt.k", 3, 1, 8, "clusters"), 5);
    EXPECT_EQ(scope(reg, "v1").sub("pu1").get_int("pipeline", 5, 3, 5, "stages"), 3);
    EXPECT_EQ(reg.declared()[1].origin, path + ":4");
    EXPECT_NO_THROW(reg.check_all_used());
    std::remove(path.c_str());
}

TEST(params, unknown_key_is_an_error_naming_it_and_its_origin) {
    registry reg;
    reg.set_override("lnt.kk=4");
    reg.get_int("lnt.k", 3, 1, 8, "clusters");
    const std::string msg = message_of([&] { reg.check_all_used(); });
    EXPECT_NE(msg.find("'lnt.kk'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--set"), std::string::npos) << msg;
}

TEST(params, out_of_range_and_malformed_values_name_the_key) {
    registry reg;
    reg.set_override("lnt.shift=9");
    reg.set_override("lnt.k=three");
    reg.set_override("lnt.th=abc");
    reg.set_override("lnt.flag=maybe");
    reg.set_override("lnt.mode=fast");
    std::string msg = message_of([&] { reg.get_int("lnt.shift", 3, 0, 7, "shift"); });
    EXPECT_NE(msg.find("'lnt.shift' = '9'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("out of range [0, 7]"), std::string::npos) << msg;
    msg = message_of([&] { reg.get_int("lnt.k", 3, 1, 8, "k"); });
    EXPECT_NE(msg.find("not an integer"), std::string::npos) << msg;
    msg = message_of([&] { reg.get_real("lnt.th", 1.0, 0, 10, "th"); });
    EXPECT_NE(msg.find("not a number"), std::string::npos) << msg;
    msg = message_of([&] { reg.get_bool("lnt.flag", false, "f"); });
    EXPECT_NE(msg.find("not a boolean"), std::string::npos) << msg;
    msg = message_of([&] { reg.get_string("lnt.mode", "lt", {"lt", "at"}, "m"); });
    EXPECT_NE(msg.find("one of lt|at"), std::string::npos) << msg;
}

// Integers are decimal or 0x hexadecimal, never octal; a value past int64 is out of range
// like any other value past the range, not "not an integer".
TEST(params, integers_are_decimal_or_hex_and_overflow_is_out_of_range) {
    const auto value_of = [](const std::string& text) {
        registry reg;
        reg.set_override("x=" + text);
        return reg.get_int("x", 0, std::numeric_limits<int64_t>::min(),
                           std::numeric_limits<int64_t>::max(), "x");
    };
    EXPECT_EQ(value_of("20"), 20);
    EXPECT_EQ(value_of("+20"), 20);
    EXPECT_EQ(value_of("-20"), -20);
    EXPECT_EQ(value_of("0x14"), 20);
    EXPECT_EQ(value_of("0X1f"), 31);
    EXPECT_EQ(value_of("-0x14"), -20);
    EXPECT_EQ(value_of("010"), 10) << "a leading zero is not octal";
    EXPECT_EQ(value_of("09"), 9);
    EXPECT_EQ(value_of("9223372036854775807"), std::numeric_limits<int64_t>::max());
    EXPECT_EQ(value_of("-9223372036854775808"), std::numeric_limits<int64_t>::min());
    for (const char* text : {"99999999999999999999", "9223372036854775808", "-9223372036854775809",
                             "0x10000000000000000"}) {
        const std::string msg = message_of([&] { value_of(text); });
        EXPECT_NE(msg.find(std::string("'x' = '") + text + "' (from --set): out of range ["),
                  std::string::npos)
            << msg;
    }
    for (const char* text : {"1.5", "12abc", "--3", "0x", "0x1g", "abc", "1e3", "+", "- 3"}) {
        const std::string msg = message_of([&] { value_of(text); });
        EXPECT_NE(msg.find("not an integer (decimal, or hexadecimal after 0x)"), std::string::npos)
            << text << ": " << msg;
    }
    // The range message is the same past int64 as past the declared range.
    registry reg;
    reg.set_override("lnt.k=99999999999999999999");
    EXPECT_NE(message_of([&] { reg.get_int("lnt.k", 3, 2, 16, "k"); }).find("out of range [2, 16]"),
              std::string::npos);
}

TEST(params, reals_too_large_are_out_of_range) {
    for (const char* text : {"1e999", "-1e999", "inf"}) {
        registry reg;
        reg.set_override(std::string("r=") + text);
        const std::string msg = message_of([&] { reg.get_real("r", 1, 0, 10, "r"); });
        EXPECT_NE(msg.find("out of range [0, 10]"), std::string::npos) << text << ": " << msg;
    }
    registry reg;
    reg.set_override("r=nan");
    EXPECT_NE(message_of([&] { reg.get_real("r", 1, 0, 10, "r"); }).find("not a number"),
              std::string::npos);
}

// A boolean is what its error message lists, and nothing else.
TEST(params, booleans_accept_exactly_what_the_message_lists) {
    const auto value_of = [](const std::string& text) {
        registry reg;
        reg.set_override("b=" + text);
        return reg.get_bool("b", false, "b");
    };
    for (const char* t : {"true", "1", "on", "yes"}) EXPECT_TRUE(value_of(t)) << t;
    for (const char* f : {"false", "0", "off", "no"}) EXPECT_FALSE(value_of(f)) << f;
    for (const char* bad : {"maybe", "True", "YES", "2", "y", "t"}) {
        const std::string msg = message_of([&] { value_of(bad); });
        EXPECT_NE(msg.find("not a boolean (true|false, 1|0, on|off or yes|no)"), std::string::npos)
            << bad << ": " << msg;
    }
}

TEST(params, an_unopenable_config_file_says_why) {
    registry reg;
    const std::string msg = message_of([&] { reg.load_file("/nonexistent/lnt.cfg"); });
    EXPECT_NE(msg.find("'/nonexistent/lnt.cfg': cannot be opened (No such file or directory)"),
              std::string::npos)
        << msg;
}

TEST(params, malformed_lines_and_keys_are_errors) {
    const std::string path = write_temp("lnt.k 4\n");
    registry reg;
    const std::string msg = message_of([&] { reg.load_file(path); });
    EXPECT_NE(msg.find(path + ":1"), std::string::npos) << msg;
    EXPECT_FALSE(message_of([&] { reg.set_override("noequals"); }).empty());
    EXPECT_FALSE(message_of([&] { reg.set_override("bad key=1"); }).empty());
    EXPECT_FALSE(message_of([&] { reg.set_override("a..b=1"); }).empty());
    EXPECT_FALSE(message_of([&] { reg.set_override("a.b="); }).empty());
    EXPECT_FALSE(message_of([&] { reg.load_file("/nonexistent/lnt.cfg"); }).empty());
    std::remove(path.c_str());
}

TEST(params, redeclaring_differently_is_a_programming_error) {
    registry reg;
    reg.get_int("x", 1, 0, 2, "x");
    EXPECT_NO_THROW(reg.get_int("x", 1, 0, 2, "x"));
    EXPECT_THROW(reg.get_int("x", 2, 0, 2, "x"), error);
}

TEST(params, describe_lists_every_declared_parameter) {
    registry reg;
    reg.get_int("a.b", 1, 0, 2, "the b");
    reg.get_bool("a.c", true, "the c");
    const std::string text = reg.describe();
    EXPECT_NE(text.find("a.b = 1"), std::string::npos);
    EXPECT_NE(text.find("the c"), std::string::npos);
}

// --- TOML config files -------------------------------------------------------------------

TEST(params, toml_tables_and_dotted_keys_name_the_same_parameters) {
    const std::string path = write_temp("lnt.k = 4\n"
                                        "[v1.pu0]\n"
                                        "clock_mhz = 100.5  # a comment\n"
                                        "use_div = true\n"
                                        "\n"
                                        "[v1]\n"
                                        "pu1.policy = \"drop # not a comment\"\n");
    registry reg;
    reg.load_file(path);
    EXPECT_EQ(reg.given_keys(), (std::vector<std::string>{"lnt.k", "v1.pu0.clock_mhz",
                                                          "v1.pu0.use_div", "v1.pu1.policy"}));
    EXPECT_EQ(reg.get_int("lnt.k", 3, 1, 8, "k"), 4);
    EXPECT_EQ(scope(reg, "v1.pu0").get_real("clock_mhz", 100, 1, 500, "clock"), 100.5);
    EXPECT_EQ(reg.declared().back().origin, path + ":3");
    EXPECT_TRUE(reg.get_bool("v1.pu0.use_div", false, "div"));
    EXPECT_EQ(reg.get_string("v1.pu1.policy", "x", {}, "p"), "drop # not a comment");
    EXPECT_EQ(reg.declared().back().origin, path + ":7");
    EXPECT_NO_THROW(reg.check_all_used());
    std::remove(path.c_str());
}

// The files before TOML had unquoted words and numbers TOML has no literal for: they are read
// as the text they are, by the parameter's type, as --set reads them.
TEST(params, values_toml_cannot_read_are_taken_as_text_as_before) {
    const std::string path = write_temp("v1.camera.policy = drop\n"
                                        "a.flag = yes\n"
                                        "a.octal_looking = 010\n"
                                        "a.negative_hex = -0x14\n"
                                        "a.upper_hex = 0X1f\n"
                                        "[v1.pu2]\n"
                                        "mode = on   # in a table too\n");
    registry reg;
    reg.load_file(path);
    EXPECT_EQ(reg.get_string("v1.camera.policy", "block", {"block", "drop"}, "p"), "drop");
    EXPECT_TRUE(reg.get_bool("a.flag", false, "f"));
    EXPECT_EQ(reg.get_int("a.octal_looking", 0, 0, 100, "o"), 10);
    EXPECT_EQ(reg.get_int("a.negative_hex", 0, -100, 100, "n"), -20);
    EXPECT_EQ(reg.get_int("a.upper_hex", 0, 0, 100, "u"), 31);
    EXPECT_TRUE(reg.get_bool("v1.pu2.mode", false, "m"));
    EXPECT_EQ(reg.declared().back().origin, path + ":7");
    std::remove(path.c_str());
}

// Only a line of its own is read the old way: one inside a TOML multi-line string is text.
TEST(params, a_multi_line_string_is_not_read_as_legacy_lines) {
    const std::string path = write_temp("a.note = \"\"\"\nx = bare words\n\"\"\"\nb.mode = fast\n");
    registry reg;
    reg.load_file(path);
    EXPECT_EQ(reg.get_string("a.note", "", {}, "n"), "x = bare words\n");
    EXPECT_EQ(reg.get_string("b.mode", "", {}, "m"), "fast");
    EXPECT_EQ(reg.declared().back().origin, path + ":4");
    std::remove(path.c_str());
}

// A TOML float is not an integer, as "3.0" is not one from --set; a TOML integer is a real.
TEST(params, toml_numbers_are_checked_by_the_parameters_type) {
    const std::string path = write_temp("a.k = 3.0\na.big = 1e3\na.r = 2\n");
    registry reg;
    reg.load_file(path);
    const std::string msg = message_of([&] { reg.get_int("a.k", 3, 1, 8, "k"); });
    EXPECT_NE(msg.find("'a.k' = '3.0' (from " + path + ":1): not an integer"), std::string::npos)
        << msg;
    EXPECT_EQ(reg.get_real("a.big", 1, 0, 1e4, "b"), 1000.0);
    EXPECT_EQ(reg.get_real("a.r", 1, 0, 10, "r"), 2.0);
    std::remove(path.c_str());
}

TEST(params, a_toml_syntax_error_names_file_line_and_the_line) {
    for (const auto& [text, line, quoted] : std::vector<std::tuple<std::string, int, std::string>>{
             {"lnt.k = 3\n[v1.pu0\nclock_mhz = 1\n", 2, "[v1.pu0"},
             {"# fine\n\nlnt.k = \"3\n", 3, "lnt.k = \"3"},
             {"lnt.k = 3\nlnt.k = 4\n", 2, "lnt.k = 4"}, // TOML sets a key once
         }) {
        const std::string path = write_temp(text);
        registry reg;
        const std::string msg = message_of([&] { reg.load_file(path); });
        EXPECT_NE(msg.find("config file " + path + ":" + std::to_string(line) + ":"),
                  std::string::npos)
            << text << ": " << msg;
        EXPECT_NE(msg.find("not TOML"), std::string::npos) << msg;
        EXPECT_NE(msg.find("in '" + quoted + "'"), std::string::npos) << msg;
        EXPECT_TRUE(reg.given_keys().empty()) << "nothing of a broken file is taken";
        std::remove(path.c_str());
    }
}

TEST(params, toml_values_that_are_no_parameter_value_are_errors_naming_them) {
    const std::string path = write_temp("a.list = [1, 2]\n");
    registry reg;
    const std::string msg = message_of([&] { reg.load_file(path); });
    EXPECT_NE(msg.find("'a.list' (from " + path + ":1): an array is not a parameter value"),
              std::string::npos)
        << msg;
    std::remove(path.c_str());
}

// --- did you mean ------------------------------------------------------------------------

TEST(params, an_unknown_key_names_the_declared_key_it_most_likely_meant) {
    registry reg;
    reg.set_override("v1.pu0.clok_mhz=1");
    reg.set_override("lnt.nothing_like_it=1");
    reg.get_real("v1.pu0.clock_mhz", 100, 1, 500, "clock");
    reg.get_int("lnt.k", 3, 1, 8, "k");
    const std::string msg = message_of([&] { reg.check_all_used(); });
    EXPECT_NE(msg.find("'v1.pu0.clok_mhz' (from --set; did you mean 'v1.pu0.clock_mhz'?)"),
              std::string::npos)
        << msg;
    EXPECT_NE(msg.find("'lnt.nothing_like_it' (from --set)"), std::string::npos) << msg;
}

TEST(params, nearest_counts_edits_and_swaps_within_a_quarter_of_the_word) {
    using lnt::config::nearest;
    const std::vector<std::string> options = {"--frames", "--variant", "--resize", "--out"};
    EXPECT_EQ(nearest("--fraems", options), "--frames") << "two letters swapped: one edit";
    EXPECT_EQ(nearest("--frame", options), "--frames");
    EXPECT_EQ(nearest("--varaint", options), "--variant");
    EXPECT_EQ(nearest("--ot", options), "--out") << "one edit at least is allowed";
    EXPECT_EQ(nearest("--fxxmes", options), "--frames") << "two edits in eight characters";
    EXPECT_EQ(nearest("--fxxxes", options), "") << "three edits are too many for eight";
    EXPECT_EQ(nearest("--bogus", options), "");
    EXPECT_EQ(nearest("--frames", options), "") << "the word itself is no suggestion";
    EXPECT_EQ(nearest("rnu", {"run", "bench"}), "run");
}
