#include "config/params.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <string>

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
