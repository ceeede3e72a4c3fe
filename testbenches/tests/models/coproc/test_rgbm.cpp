// RGBM: S2's ROI means against the spec's formula (lnt-algorithm.md S2: a_k = sum of z_k,
// mu_k = a_k >> (P+Q)) on random and extreme ROIs, and its cycles against the schedule in
// rgbm.hpp worked out here.
#include "coproc_bench.hpp"
#include "models/coproc/rgbm.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>

using lnt::models::coproc::rgbm;
using lnt::test::coproc_registry;
using lnt::test::scripted_word;

namespace {

using roi_bytes = std::vector<uint8_t>; // interleaved R G B R G B ..., 3n bytes
using sums = std::array<uint32_t, 3>;

// The spec: per channel the sum of the ROI's bytes, shifted.
sums expected(const roi_bytes& roi, unsigned shift) {
    uint64_t a[3] = {0, 0, 0};
    for (std::size_t i = 0; i < roi.size(); ++i) a[i % 3] += roi[i];
    return {uint32_t(a[0] >> shift), uint32_t(a[1] >> shift), uint32_t(a[2] >> shift)};
}

// One mean call: the command, the shift, then the bytes four a word (byte 0 in [7:0]) as the
// PU's lw loads them; a short last word has zeros past the ROI (the co-processor ignores them
// whatever they are; see the test with garbage there). Words `spacing` cycles apart.
std::vector<scripted_word> script(const roi_bytes& roi, unsigned shift, uint64_t spacing = 0,
                                  uint64_t start = 0, uint32_t pad = 0) {
    const uint32_t n = uint32_t(roi.size() / 3);
    std::vector<scripted_word> s{lnt::test::command(rgbm::op_mean, n, start),
                                 lnt::test::data(shift, spacing ? start + spacing : 0)};
    uint64_t at = start + spacing;
    for (std::size_t i = 0; i < roi.size(); i += 4) {
        uint32_t word = 0;
        for (std::size_t k = 0; k < 4; ++k)
            word |= uint32_t(i + k < roi.size() ? roi[i + k] : (pad >> (8 * k)) & 0xff) << (8 * k);
        at += spacing;
        s.push_back(lnt::test::data(word, spacing ? at : 0));
    }
    return s;
}

std::vector<sums> results(const lnt::test::coproc_run& r) {
    std::vector<sums> out;
    for (std::size_t i = 0; i + 2 < r.results.size(); i += 3)
        out.push_back(
            {r.results[i].word.data, r.results[i + 1].word.data, r.results[i + 2].word.data});
    return out;
}

roi_bytes random_roi(uint32_t n, unsigned seed) {
    std::mt19937 rng(seed);
    roi_bytes roi(std::size_t(n) * 3);
    for (auto& v : roi) v = uint8_t(rng());
    return roi;
}

roi_bytes filled(uint32_t n, uint8_t v) {
    return roi_bytes(std::size_t(n) * 3, v);
}

// The cycles a reader that gets as soon as it can starts its gets: word k is readable `link`
// after it was sent at sent[k], and a get takes get_cycles.
std::vector<uint64_t> reader_starts(const std::vector<uint64_t>& sent, uint64_t link,
                                    uint64_t get_cycles) {
    std::vector<uint64_t> starts;
    for (std::size_t k = 0; k < sent.size(); ++k)
        starts.push_back(std::max(sent[k] + link, k ? starts.back() + get_cycles : 0));
    return starts;
}

constexpr uint32_t roi_pixels = 8192; // 2^(P+Q), P = 6, Q = 7
constexpr unsigned roi_shift = 13;

TEST(rgbm, random_full_roi_matches_the_spec_and_ends_with_the_end_signal) {
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    const auto roi = random_roi(roi_pixels, 5);
    const auto run = lnt::test::drive(cp, script(roi, roi_shift), 3);
    ASSERT_EQ(run.results.size(), 3u);
    EXPECT_EQ(results(run)[0], expected(roi, roi_shift));
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(run.results[i].word.control, i == 2) << i;
    EXPECT_EQ(cp.calls(), 1u);
    // One operation a pixel word on each slice: 3 * 8192 / 4 words.
    for (std::size_t s = 0; s < 3; ++s) EXPECT_EQ(cp.slice_ops(s), 6144u) << s;
}

TEST(rgbm, unshifted_sums_of_a_random_roi) {
    // Shift 0: data_out is the whole sum a_k (up to 255 * 8192 = 2088960, 21 bits).
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    const auto roi = random_roi(roi_pixels, 6);
    const auto run = lnt::test::drive(cp, script(roi, 0), 3);
    EXPECT_EQ(results(run)[0], expected(roi, 0));
}

TEST(rgbm, extreme_rois_back_to_back_calls) {
    // All 255 is the largest sum (2088960 a channel); all 0 the smallest; alternating pixels
    // (0,0,0)/(255,255,255) and alternating bytes (every channel sees both values, with the
    // phase of the byte lanes) exercise every lane's routing.
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    roi_bytes alt_pixels(roi_pixels * 3), alt_bytes(roi_pixels * 3), ramp(roi_pixels * 3);
    for (std::size_t i = 0; i < alt_pixels.size(); ++i) {
        alt_pixels[i] = uint8_t((i / 3) % 2 ? 255 : 0);
        alt_bytes[i] = uint8_t(i % 2 ? 255 : 0);
        ramp[i] = uint8_t(i % 3 == 0 ? 255 : i % 3 == 1 ? 0 : 128); // R, G, B distinct
    }
    const std::vector<roi_bytes> rois = {
        filled(roi_pixels, 255), filled(roi_pixels, 0), alt_pixels, alt_bytes, ramp,
        filled(roi_pixels, 255)};
    std::vector<scripted_word> s;
    for (std::size_t i = 0; i < rois.size(); ++i) {
        // The last call unshifted: the largest sum, 255 * 8192, on data_out.
        const auto one = script(rois[i], i + 1 < rois.size() ? roi_shift : 0);
        s.insert(s.end(), one.begin(), one.end());
    }
    const auto run = lnt::test::drive(cp, s, 3 * rois.size());
    const auto got = results(run);
    ASSERT_EQ(got.size(), rois.size());
    for (std::size_t i = 0; i + 1 < rois.size(); ++i)
        EXPECT_EQ(got[i], expected(rois[i], roi_shift)) << i;
    EXPECT_EQ(got[0], (sums{255, 255, 255}));
    EXPECT_EQ(got[1], (sums{0, 0, 0}));
    EXPECT_EQ(got[4], (sums{255, 0, 128}));
    EXPECT_EQ(got[5], (sums{255u * 8192, 255u * 8192, 255u * 8192}));
    EXPECT_EQ(cp.calls(), rois.size());
}

TEST(rgbm, rois_that_end_inside_a_word_ignore_the_bytes_past_them) {
    // n not a multiple of 4: the last word has 1, 2 or 3 bytes of the ROI; the rest is
    // garbage (0xff here) the lane enables keep out. One call each, back to back.
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    // Tails of 3, 2 and 1 bytes (n = 1, 2, 3), and again after full words (5, 14). Five calls:
    // their 15 results fit the output FIFO, which the bench's reader may not empty until the
    // writer is done (a short script never yields).
    const std::vector<uint32_t> sizes = {1, 2, 3, 5, 14};
    std::vector<roi_bytes> rois;
    std::vector<scripted_word> s;
    uint64_t words = 0;
    for (uint32_t n : sizes) {
        rois.push_back(random_roi(n, 100 + n));
        const auto one = script(rois.back(), 0, 0, 0, 0xffffffff);
        s.insert(s.end(), one.begin(), one.end());
        words += (3 * n + 3) / 4;
    }
    const auto run = lnt::test::drive(cp, s, 3 * sizes.size());
    const auto got = results(run);
    ASSERT_EQ(got.size(), sizes.size());
    for (std::size_t i = 0; i < sizes.size(); ++i)
        EXPECT_EQ(got[i], expected(rois[i], 0)) << sizes[i];
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(cp.slice_ops(k), words) << k;
}

// The schedule (rgbm.hpp): the last pixel word, latched at L, issues at L + 1, the sums are
// ready at L + 1 + lat and data_out sends R, G, B from then, one a cycle.
std::vector<uint64_t> sends_after(uint64_t L, uint64_t lat) {
    return {L + 1 + lat, L + 2 + lat, L + 3 + lat};
}

TEST(rgbm, cycles_follow_the_schedule_when_the_pu_is_slower) {
    // Words 6 cycles apart, like the firmware's loop: each is latched a link latency after
    // its put starts.
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    const auto roi = random_roi(64, 9);
    const auto run = lnt::test::drive(cp, script(roi, 6, 6, 10), 3);
    ASSERT_EQ(run.results.size(), 3u);
    EXPECT_EQ(results(run)[0], expected(roi, 6));
    const unsigned lat = cp.latency(0);
    EXPECT_EQ(lat, 2u); // AREG/CREG + PREG: no multiplier
    const uint64_t L = run.put_cycles.back() + cp.from_pu().latency_cycles();
    const auto want =
        reader_starts(sends_after(L, lat), cp.to_pu().latency_cycles(), cp.to_pu().get_cycles());
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(run.results[k].readable_cycle, want[k]) << k;
    EXPECT_EQ(cp.from_pu().full_stall_cycles(), 0u);
    // The call: from the command's latch to the end signal's send + 1.
    EXPECT_EQ(cp.stat("busy_cycles"), L + 4 + lat - (10 + cp.from_pu().latency_cycles()));
}

// Puts as fast as the link allows (a word a cycle): RGBM takes one a cycle (II = 1), so the
// writer never stalls and the last word is latched (number of words - 1) cycles after the
// first. Two calls back to back: the second command is latched the cycle after the first
// call's last word, while data_out still sends its results.
void back_to_back(std::initializer_list<std::pair<const char*, const char*>> sets) {
    coproc_registry reg(sets);
    rgbm cp("rgbm", reg.scope());
    const auto roi = random_roi(roi_pixels, 21), roi2 = random_roi(roi_pixels, 22);
    auto s = script(roi, roi_shift);
    const auto s2 = script(roi2, roi_shift);
    s.insert(s.end(), s2.begin(), s2.end());
    const auto run = lnt::test::drive(cp, s, 6);
    const auto got = results(run);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0], expected(roi, roi_shift));
    EXPECT_EQ(got[1], expected(roi2, roi_shift));
    EXPECT_EQ(cp.from_pu().full_stall_cycles(), 0u);
    const uint64_t words = 2 + 6144, link = cp.from_pu().latency_cycles();
    for (std::size_t k = 0; k < run.put_cycles.size(); ++k)
        ASSERT_EQ(run.put_cycles[k], k * cp.from_pu().put_cycles()) << k;
    const uint64_t first = link; // the command, put at 0
    const uint64_t L1 = first + words - 1, L2 = L1 + words;
    std::vector<uint64_t> sent = sends_after(L1, cp.latency(0));
    for (uint64_t c : sends_after(L2, cp.latency(0))) sent.push_back(c);
    const auto want = reader_starts(sent, cp.to_pu().latency_cycles(), cp.to_pu().get_cycles());
    for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(run.results[k].readable_cycle, want[k]) << k;
}

TEST(rgbm, back_to_back_puts_never_stall_the_writer) {
    back_to_back({});
}

TEST(rgbm, back_to_back_schedule_holds_without_the_input_registers) {
    back_to_back({{"cp.dsp.areg", "0"}, {"cp.dsp.creg", "0"}, {"cp.dsp.ctrlreg", "0"}});
}

// An add slice's paths to P (models/README.md, DSP48E1): A:B = AREG + PREG, C = CREG + PREG,
// each control = its register + PREG; the latency is the longest, as the FSM presents an
// operation's controls with its operands.
TEST(rgbm, latency_is_the_longest_path_to_p_the_controls_included) {
    const auto latency = [](std::initializer_list<std::pair<const char*, const char*>> sets) {
        return lnt::test::slice_latency<rgbm>(sets, 0);
    };
    EXPECT_EQ(latency({}), 2u);
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"}}), 2u);                          // C, OPMODE: 2
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"}, {"cp.dsp.creg", "0"}}), 2u);    // OPMODE: 2
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"}, {"cp.dsp.ctrlreg", "0"}}), 2u); // C: 2
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"}, {"cp.dsp.creg", "0"}, {"cp.dsp.ctrlreg", "0"}}), 1u);
}

// The sums accumulate in P: PREG = 0 is refused before anything runs, naming the key.
TEST(rgbm, preg_0_is_a_configuration_error_naming_the_key) {
    coproc_registry reg({{"cp.dsp.preg", "0"}});
    try {
        rgbm cp("rgbm", reg.scope());
        FAIL() << "constructed with PREG = 0";
    } catch (const lnt::config::error& e) {
        EXPECT_NE(std::string(e.what()).find("cp.dsp.preg = 0: the RGBM co-processor's"),
                  std::string::npos)
            << e.what();
    }
}

// The firmware gets RGBM's three sums after the call; with room for two in data_out the third
// cannot be sent, and the model (which cannot stall the FSM on a full FIFO) says which key.
TEST(rgbm, an_output_fifo_shallower_than_a_calls_results_names_its_depth_key) {
    coproc_registry reg({{"cp.fsl_out.depth", "2"}});
    rgbm cp("rgbm", reg.scope());
    try {
        lnt::test::drive(cp, script(random_roi(8, 3), 0), 0);
        FAIL() << "three results sent into a FIFO of two";
    } catch (const lnt::config::error& e) {
        EXPECT_NE(std::string(e.what()).find("cp.fsl_out.depth = 2: rgbm.fsl_out is full"),
                  std::string::npos)
            << e.what();
    }
}

using lnt::models::coproc::protocol_error;

TEST(rgbm, data_without_a_command_is_a_protocol_error) {
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::data(1)}, 0), protocol_error);
}

TEST(rgbm, an_unknown_command_is_a_protocol_error) {
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(7, 8)}, 0), protocol_error);
}

TEST(rgbm, an_empty_roi_is_a_protocol_error) {
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::command(rgbm::op_mean, 0)}, 0), protocol_error);
}

TEST(rgbm, a_shift_wider_than_p_is_a_protocol_error) {
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    EXPECT_THROW(
        lnt::test::drive(cp, {lnt::test::command(rgbm::op_mean, 8), lnt::test::data(48)}, 0),
        protocol_error);
}

TEST(rgbm, a_command_before_the_last_pixel_word_is_a_protocol_error) {
    coproc_registry reg;
    rgbm cp("rgbm", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp,
                                  {lnt::test::command(rgbm::op_mean, 8), lnt::test::data(3),
                                   lnt::test::data(0), lnt::test::command(rgbm::op_mean, 8)},
                                  0),
                 protocol_error);
}

} // namespace
