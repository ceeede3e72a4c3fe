// RGBV: S3's ROI variance against the spec's formula (lnt-algorithm.md S3: sigma^2_k =
// (sum of (z_k - mu_k)^2) >> (P+Q), mu_k the 8-bit mean of S2) on random and extreme ROIs
// and means, and its cycles against the schedule in rgbv.hpp worked out here, with the input
// link's FIFO rules (fsl_link.hpp) when the co-processor back-pressures the writer.
#include "coproc_bench.hpp"
#include "models/coproc/rgbv.hpp"

#include <gtest/gtest.h>

#include <array>
#include <random>

using lnt::models::coproc::rgbv;
using lnt::test::coproc_registry;
using lnt::test::scripted_word;

namespace {

using roi_bytes = std::vector<uint8_t>; // interleaved R G B R G B ..., 3n bytes
using triple = std::array<uint32_t, 3>;

// The spec's S2 mean and S3 variance.
triple spec_mean(const roi_bytes& roi, unsigned shift) {
    uint64_t a[3] = {0, 0, 0};
    for (std::size_t i = 0; i < roi.size(); ++i) a[i % 3] += roi[i];
    return {uint32_t(a[0] >> shift), uint32_t(a[1] >> shift), uint32_t(a[2] >> shift)};
}
triple spec_variance(const roi_bytes& roi, const triple& mu, unsigned shift) {
    uint64_t s[3] = {0, 0, 0};
    for (std::size_t i = 0; i < roi.size(); ++i) {
        const int64_t d = int64_t(roi[i]) - int64_t(mu[i % 3]);
        s[i % 3] += uint64_t(d * d);
    }
    return {uint32_t(s[0] >> shift), uint32_t(s[1] >> shift), uint32_t(s[2] >> shift)};
}

// One variance call: the command, the parameter word, then the bytes four a word (byte 0 in
// [7:0]); bytes of the last word past the ROI are `pad`'s. Words `spacing` cycles apart.
std::vector<scripted_word> script(const roi_bytes& roi, const triple& mu, unsigned shift,
                                  uint64_t spacing = 0, uint64_t start = 0, uint32_t pad = 0) {
    const uint32_t n = uint32_t(roi.size() / 3);
    std::vector<scripted_word> s{
        lnt::test::command(rgbv::op_variance, n, start),
        lnt::test::data(rgbv::parameter_word(uint8_t(mu[0]), uint8_t(mu[1]), uint8_t(mu[2]), shift),
                        spacing ? start + spacing : 0)};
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

std::vector<triple> results(const lnt::test::coproc_run& r) {
    std::vector<triple> out;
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

constexpr uint32_t roi_pixels = 8192; // 2^(P+Q), P = 6, Q = 7
constexpr unsigned roi_shift = 13;
constexpr uint32_t roi_words = roi_pixels * 3 / 4;

TEST(rgbv, random_full_roi_with_its_mean_matches_the_spec) {
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    const auto roi = random_roi(roi_pixels, 5);
    const triple mu = spec_mean(roi, roi_shift);
    const auto run = lnt::test::drive(cp, script(roi, mu, roi_shift), 3);
    ASSERT_EQ(run.results.size(), 3u);
    EXPECT_EQ(results(run)[0], spec_variance(roi, mu, roi_shift));
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(run.results[i].word.control, i == 2) << i;
    EXPECT_EQ(cp.calls(), 1u);
    // One subtraction a word; one product a pixel on each channel's slice.
    EXPECT_EQ(cp.slice_ops(rgbv::sub_slice), roi_words);
    for (unsigned k = 0; k < 3; ++k) EXPECT_EQ(cp.slice_ops(rgbv::macc_slice(k)), roi_pixels);
}

TEST(rgbv, extreme_rois_and_means_back_to_back_calls) {
    // The largest squares: all 255 about a mean of 0 and all 0 about 255 (65025 each, the
    // differences +255 and -255, the ends of the SIMD lane's range); no spread; alternating
    // pixels and bytes about their spec means; a random ROI about a random mean; and unshifted
    // (shift 0) the largest sum, 65025 * 8192.
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    roi_bytes alt_pixels(roi_pixels * 3), alt_bytes(roi_pixels * 3);
    for (std::size_t i = 0; i < alt_pixels.size(); ++i) {
        alt_pixels[i] = uint8_t((i / 3) % 2 ? 255 : 0);
        alt_bytes[i] = uint8_t(i % 2 ? 255 : 0);
    }
    struct call {
        roi_bytes roi;
        triple mu;
        unsigned shift;
    };
    const std::vector<call> calls = {
        {filled(roi_pixels, 255), {0, 0, 0}, roi_shift},
        {filled(roi_pixels, 0), {255, 255, 255}, roi_shift},
        {filled(roi_pixels, 77), {77, 77, 77}, roi_shift},
        {alt_pixels, spec_mean(alt_pixels, roi_shift), roi_shift},
        {alt_bytes, spec_mean(alt_bytes, roi_shift), roi_shift},
        {random_roi(roi_pixels, 8), {3, 250, 128}, roi_shift},
        {filled(roi_pixels, 0), {255, 0, 255}, 0},
    };
    std::vector<scripted_word> s;
    for (const call& c : calls) {
        const auto one = script(c.roi, c.mu, c.shift);
        s.insert(s.end(), one.begin(), one.end());
    }
    const auto run = lnt::test::drive(cp, s, 3 * calls.size());
    const auto got = results(run);
    ASSERT_EQ(got.size(), calls.size());
    for (std::size_t i = 0; i < calls.size(); ++i)
        EXPECT_EQ(got[i], spec_variance(calls[i].roi, calls[i].mu, calls[i].shift)) << i;
    EXPECT_EQ(got[0], (triple{65025, 65025, 65025}));
    EXPECT_EQ(got[1], (triple{65025, 65025, 65025}));
    EXPECT_EQ(got[2], (triple{0, 0, 0}));
    EXPECT_EQ(got[6], (triple{65025u * 8192, 0, 65025u * 8192}));
    EXPECT_EQ(cp.calls(), calls.size());
}

TEST(rgbv, rois_that_end_inside_a_word_ignore_the_bytes_past_them) {
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    // Tails of 3, 2 and 1 bytes (n = 1, 2, 3), and again after full words (5, 14). Five calls:
    // their 15 results fit the output FIFO, which the bench's reader may not empty until the
    // writer is done (a short script never yields).
    const std::vector<uint32_t> sizes = {1, 2, 3, 5, 14};
    std::vector<roi_bytes> rois;
    std::vector<triple> mus;
    std::vector<scripted_word> s;
    uint64_t words = 0;
    for (uint32_t n : sizes) {
        rois.push_back(random_roi(n, 200 + n));
        mus.push_back({n * 17 % 256, n * 91 % 256, n * 201 % 256});
        const auto one = script(rois.back(), mus.back(), 0, 0, 0, 0xffffffff);
        s.insert(s.end(), one.begin(), one.end());
        words += (3 * n + 3) / 4;
    }
    const auto run = lnt::test::drive(cp, s, 3 * sizes.size());
    const auto got = results(run);
    ASSERT_EQ(got.size(), sizes.size());
    for (std::size_t i = 0; i < sizes.size(); ++i)
        EXPECT_EQ(got[i], spec_variance(rois[i], mus[i], 0)) << sizes[i];
    EXPECT_EQ(cp.slice_ops(rgbv::sub_slice), words);
}

// The schedule of rgbv.hpp with the FSL's rules, for a script of one call of n pixels (n a
// multiple of 4) whose words are put at `at` (0: as soon as the previous put ends):
//   - put m starts at the later of its `at`, the previous put's end, and (when m >= depth) the
//     free time of the slot take m - depth left, that take's cycle + 1;
//   - take m (the latch) is at the later of the FSM's free cycle and the put's start + the
//     link latency; the FSM is free a cycle after a latch, two after a pixel word's (the hold);
//   - the last word (phase 2) latched at L: SUB at L + 1, differences at r = L + 1 + lat_s; R
//     and G ready at r + lat_m, B at r + 1 + lat_m; data_out sends each when it is ready and
//     the previous has gone (a cycle each); the reader gets each from a link latency later.
struct derived {
    std::vector<uint64_t> puts, takes, sent;
    uint64_t stalls = 0;
};
derived schedule(const std::vector<scripted_word>& script, rgbv& cp) {
    derived d;
    const uint64_t depth = cp.from_pu().depth(), link = cp.from_pu().latency_cycles();
    const uint64_t put = cp.from_pu().put_cycles();
    uint64_t writer = 0, fsm = 0;
    for (std::size_t m = 0; m < script.size(); ++m) {
        const uint64_t asked = std::max(writer, script[m].at);
        const uint64_t slot = m >= depth ? d.takes[m - depth] + 1 : 0;
        const uint64_t start = std::max(asked, slot);
        d.stalls += start - asked;
        d.puts.push_back(start);
        writer = start + put;
        const uint64_t take = std::max(fsm, start + link);
        d.takes.push_back(take);
        fsm = take + (m >= 2 ? 2 : 1);
    }
    const uint64_t L = d.takes.back();
    const uint64_t r = L + 1 + cp.latency(rgbv::sub_slice);
    const uint64_t lat_m = cp.latency(rgbv::macc_slice(0));
    const uint64_t ready[3] = {r + lat_m, r + lat_m, r + 1 + lat_m};
    for (unsigned k = 0; k < 3; ++k)
        d.sent.push_back(std::max(ready[k], k ? d.sent.back() + 1 : 0));
    return d;
}

void expect_schedule(const lnt::test::coproc_run& run, const derived& d, rgbv& cp) {
    ASSERT_EQ(run.put_cycles.size(), d.puts.size());
    for (std::size_t m = 0; m < d.puts.size(); ++m)
        ASSERT_EQ(run.put_cycles[m], d.puts[m]) << "put " << m;
    EXPECT_EQ(cp.from_pu().full_stall_cycles(), d.stalls);
    ASSERT_EQ(run.results.size(), 3u);
    uint64_t reader = 0;
    for (std::size_t k = 0; k < 3; ++k) {
        const uint64_t readable = std::max(d.sent[k] + cp.to_pu().latency_cycles(), reader);
        EXPECT_EQ(run.results[k].readable_cycle, readable) << k;
        reader = readable + cp.to_pu().get_cycles();
    }
}

TEST(rgbv, cycles_follow_the_schedule_when_the_pu_is_slower) {
    // Words 6 cycles apart, like the firmware's loop: the FSM's two cycles a word never hold
    // the writer up.
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    const auto roi = random_roi(64, 9);
    const triple mu = spec_mean(roi, 6);
    const auto s = script(roi, mu, 6, 6, 10);
    const auto run = lnt::test::drive(cp, s, 3);
    EXPECT_EQ(results(run)[0], spec_variance(roi, mu, 6));
    EXPECT_EQ(cp.latency(rgbv::sub_slice), 2u);     // AREG/CREG + PREG
    EXPECT_EQ(cp.latency(rgbv::macc_slice(0)), 3u); // AREG + MREG + PREG
    const derived d = schedule(s, cp);
    EXPECT_EQ(d.stalls, 0u);
    expect_schedule(run, d, cp);
    // The last word was latched a link latency after its put.
    EXPECT_EQ(d.takes.back(), run.put_cycles.back() + cp.from_pu().latency_cycles());
}

// Puts as fast as the link allows (a word a cycle): RGBV takes a pixel word every two cycles,
// so the input FIFO fills and the writer is back-pressured, each put then waiting for the slot
// the latch 16 words before freed.
void back_to_back(std::initializer_list<std::pair<const char*, const char*>> sets) {
    coproc_registry reg(sets);
    rgbv cp("rgbv", reg.scope());
    const auto roi = random_roi(roi_pixels, 31);
    const triple mu = spec_mean(roi, roi_shift);
    const auto s = script(roi, mu, roi_shift);
    const auto run = lnt::test::drive(cp, s, 3);
    EXPECT_EQ(results(run)[0], spec_variance(roi, mu, roi_shift));
    const derived d = schedule(s, cp);
    EXPECT_GT(d.stalls, 0u);
    expect_schedule(run, d, cp);
    // Two cycles a pixel word from the first (latched at 3: put at 2, a link latency later).
    EXPECT_EQ(d.takes.back(), 2 + cp.from_pu().latency_cycles() + 2 * (roi_words - 1));
}

TEST(rgbv, back_to_back_puts_are_fsm_bound_and_stall_the_writer) {
    back_to_back({});
}

TEST(rgbv, back_to_back_schedule_holds_without_the_input_and_multiplier_registers) {
    back_to_back({{"cp.dsp.areg", "0"}, {"cp.dsp.mreg", "0"}, {"cp.dsp.ctrlreg", "0"}});
}

// A MACC slice's paths to P: A, B through the multiplier = AREG + MREG + PREG, INMODE =
// INMODEREG + MREG + PREG, C = CREG + PREG, OPMODE = OPMODEREG + PREG; the latency is the
// longest (the controls come with the operands).
TEST(rgbv, macc_latency_is_the_longest_path_to_p_the_controls_included) {
    const auto latency = [](std::initializer_list<std::pair<const char*, const char*>> sets) {
        return lnt::test::slice_latency<rgbv>(sets, 1);
    };
    EXPECT_EQ(latency({}), 3u);
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"}}), 3u); // INMODE through MREG: 3
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"}, {"cp.dsp.ctrlreg", "0"}}), 2u);
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"}, {"cp.dsp.ctrlreg", "0"}, {"cp.dsp.mreg", "0"}}),
              2u); // C: 2
    EXPECT_EQ(latency({{"cp.dsp.areg", "0"},
                       {"cp.dsp.ctrlreg", "0"},
                       {"cp.dsp.mreg", "0"},
                       {"cp.dsp.creg", "0"}}),
              1u);
}

using lnt::models::coproc::protocol_error;

TEST(rgbv, data_without_a_command_is_a_protocol_error) {
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp, {lnt::test::data(1)}, 0), protocol_error);
}

TEST(rgbv, a_shift_wider_than_p_is_a_protocol_error) {
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp,
                                  {lnt::test::command(rgbv::op_variance, 8),
                                   lnt::test::data(rgbv::parameter_word(1, 2, 3, 48))},
                                  0),
                 protocol_error);
}

TEST(rgbv, a_parameter_with_its_top_bits_set_is_a_protocol_error) {
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp,
                                  {lnt::test::command(rgbv::op_variance, 8),
                                   lnt::test::data(0x80000000u | 13u << 24)},
                                  0),
                 protocol_error);
}

TEST(rgbv, a_command_before_the_last_pixel_word_is_a_protocol_error) {
    coproc_registry reg;
    rgbv cp("rgbv", reg.scope());
    EXPECT_THROW(lnt::test::drive(cp,
                                  {lnt::test::command(rgbv::op_variance, 8),
                                   lnt::test::data(rgbv::parameter_word(1, 2, 3, 3)),
                                   lnt::test::data(0), lnt::test::command(rgbv::op_variance, 8)},
                                  0),
                 protocol_error);
}

} // namespace
