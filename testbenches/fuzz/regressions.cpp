// Every finding of the fuzzers, by name: its input (corpus/<harness>/regression-*) and the clear
// error it gives now. The corpus replay (fuzz.<harness>) runs the same inputs through the harness.
#include "config/params.hpp"
#include "report/compare.hpp"
#include "streams/streams.hpp"
#include "testbench/faults.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <utility>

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

// A summary.json whose fields compare reads had other types was accepted by read_summary, then
// compare threw the JSON library's exception: "lnt-sim: error: [json.exception.type_error.302]
// type must be string, but is number", naming no file.
TEST(compare_summary, a_variant_name_that_is_a_number_is_an_error_naming_the_file) {
    const std::string path =
        corpus_file("compare_summary", "regression-variant-name-a-number.json");
    const std::string msg = error_of<std::runtime_error>([&] { lnt::report::read_summary(path); });
    expect_in(msg, path + ": not an lnt-sim summary (a variant whose name is not a string)");
}

TEST(compare_summary, a_stage_without_mean_cycles_is_an_error_naming_the_file) {
    const std::string path =
        corpus_file("compare_summary", "regression-stage-without-mean-cycles.json");
    const std::string msg = error_of<std::runtime_error>([&] { lnt::report::read_summary(path); });
    expect_in(msg, path + ": not an lnt-sim summary (variant v1: stage S1 without a numeric "
                          "mean_cycles)");
}

TEST(compare_summary, a_parameter_that_is_not_a_string_is_an_error_naming_the_file) {
    const std::string path =
        corpus_file("compare_summary", "regression-parameter-not-a-string.json");
    const std::string msg = error_of<std::runtime_error>([&] { lnt::report::read_summary(path); });
    expect_in(msg, path + ": not an lnt-sim summary (parameter lnt.k is not a string)");
}

TEST(compare_summary, a_run_that_is_not_an_object_is_an_error_naming_the_file) {
    const std::string path = corpus_file("compare_summary", "regression-run-not-an-object.json");
    const std::string msg = error_of<std::runtime_error>([&] { lnt::report::read_summary(path); });
    expect_in(msg, path + ": not an lnt-sim summary (\"run\" is not an object)");
}

// libjpeg decodes missing data as grey: 281 bytes declaring a 42560x23472 frame took 3 GB and 36 s
// before the frame-size check (with --resize, longer). Now refused before decoding; the second
// hides its frame size behind a stuffed zero (FF 00), which libjpeg skips as stray data.
TEST(image_frame, a_gigapixel_jpeg_of_a_few_hundred_bytes_is_refused_before_decoding) {
    for (const auto& [name, bytes] :
         {std::pair<std::string, std::string>{"regression-a-gigapixel-jpeg-in-281-bytes.jpg",
                                              "281"},
          {"regression-a-gigapixel-jpeg-behind-a-stuffed-zero.jpg", "295"}}) {
        const std::string path = corpus_file("image_frame", name);
        lnt::streams::stream_options opts;
        opts.resize = true;
        const std::string msg = error_of<lnt::streams::stream_error>(
            [&] { lnt::streams::load_frame_file(path, opts); });
        expect_in(msg, path + ": truncated JPEG (a 42560x23472 frame in " + bytes + " bytes)");
    }
}

// The same through --truth: an APP0 segment with a length of 1, which libjpeg reads as empty and
// the probe took as the end, hid a 27285x22950 mask (626 MB, 4 s) in 120 bytes.
TEST(truth_mask, a_gigapixel_jpeg_behind_a_short_segment_is_refused_before_decoding) {
    const std::string path =
        corpus_file("truth_mask", "regression-a-gigapixel-jpeg-with-a-short-app0-length.jpg");
    const std::string msg = error_of<lnt::streams::stream_error>(
        [&] { lnt::streams::load_truth_file(path, 640, 480, true); });
    expect_in(msg, path + ": truncated JPEG (a 27285x22950 frame in 120 bytes)");
}
