// PU0's S1 with its three RGBfil co-processors (V2 and V3): the fused row (PU, links and
// co-processor stepped in one loop) gives what the HAL path gives, cycle for cycle and count
// for count, and both give the spec's filter (lnt-algorithm.md S1). Each case runs two PUs
// side by side on the same rows, one per path, under settings that move the times apart: a
// full input FIFO stalling the PU, a co-processor on another clock (times off the PU's cycle
// grid), slower FSL instructions, a slower LMB, fractional hazard costs, the 3-stage pipeline.
#include "config/params.hpp"
#include "models/common/initiator.hpp"
#include "models/microblaze/microblaze.hpp"
#include "variants/common/pu0_rgbfil.hpp"
#include "variants/common/pu_context.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace lnt;
using variants::pu0_rgbfil_compute;

namespace {

using settings = std::vector<std::pair<std::string, std::string>>;

int reflect(int i, int n) {
    if (i < 0) return -i;
    if (i >= n) return 2 * n - 2 - i;
    return i;
}

// The spec's S1 for one decimated row: per channel, (sum w[a] w[b] f + 128) >> 8 over the five
// tap rows and columns 2j-2 .. 2j+2, reflect-101 at the borders.
std::vector<uint8_t> expected_row(const std::vector<std::vector<uint8_t>>& rows, int width) {
    const int w[5] = {1, 4, 6, 4, 1};
    std::vector<uint8_t> out(std::size_t(3 * (width / 2)));
    for (int j = 0; j < width / 2; ++j)
        for (int c = 0; c < 3; ++c) {
            int sum = 0;
            for (int a = 0; a < 5; ++a)
                for (int b = 0; b < 5; ++b)
                    sum += w[a] * w[b] *
                           rows[std::size_t(a)][std::size_t(3 * reflect(2 * j - 2 + b, width) + c)];
            out[std::size_t(3 * j + c)] = uint8_t((sum + 128) >> 8);
        }
    return out;
}

struct row_case {
    int width;
    std::vector<std::vector<uint8_t>> rows; // five tap rows, interleaved RGB
};

std::vector<row_case> random_rows() {
    std::mt19937 rng(2026);
    std::vector<row_case> out;
    for (const int width : {8, 64, 16, 320, 40}) {
        row_case r{width, {}};
        for (int t = 0; t < 5; ++t) {
            std::vector<uint8_t> row(std::size_t(3 * width));
            for (auto& v : row) v = uint8_t(rng());
            r.rows.push_back(std::move(row));
        }
        out.push_back(std::move(r));
    }
    return out;
}

// One PU with its three RGBfil, filtering `rows` on `path`, with firmware work of its own
// between the rows (loads at the 5-stage pipeline's fractional cost) so that the rows start at
// varied fractions of a cycle.
struct side : sc_core::sc_module {
    side(const sc_core::sc_module_name& name, config::registry& reg, bool fused)
        : sc_module(name), compute(fused),
          pu("pu0", config::scope(reg, basename() + std::string(".pu0"))),
          memory("data", config::scope(reg, basename() + std::string(".data"))),
          units(variants::make_pu0_rgbfil(config::scope(reg, basename()), pu, compute)),
          region(pu.lmb(), 0, 8192) {
        pu.dp().socket.bind(memory.socket());
    }

    void run(const std::vector<row_case>& cases) {
        pu.run([this, &cases](models::microblaze& m) {
            variants::pu_ctx ctx(m);
            for (const row_case& r : cases) {
                variants::local_view<uint8_t> rows[5];
                for (std::size_t t = 0; t < 5; ++t) {
                    rows[t] = ctx.view<uint8_t>(region, 1024 * t);
                    for (std::size_t i = 0; i < r.rows[t].size(); ++i)
                        *rows[t].at(i) = r.rows[t][i];
                }
                const auto out = ctx.view<uint8_t>(region, 5 * 1024);
                ctx.charge(models::op_mix{1, 3, 0, 0, 0, 0, 1, 0});
                compute.decimate_row(ctx, rows, r.width, ctx.view<uint16_t>(region, 6 * 1024), out);
                got.emplace_back(out.at(0), out.at(0) + 3 * (r.width / 2));
            }
            ctx.flush();
            end_cycle = m.cycle();
        });
    }

    pu0_rgbfil_compute compute;
    models::microblaze pu;
    models::axi_bram memory;
    std::vector<std::unique_ptr<models::coproc::rgbfil>> units;
    variants::local_region region;
    std::vector<std::vector<uint8_t>> got;
    uint64_t end_cycle = 0;
};

void expect_same(const models::component& a, const models::component& b) {
    EXPECT_EQ(a.statistics(), b.statistics()) << a.name() << " vs " << b.name();
}

// Both paths on the same rows under `sets` (keys below `a.` and `b.` alike); `fused_channels`
// is how many channel rows the fused side must have run on its path; `also` checks more of it.
void fused_matches_hal(const settings& sets, uint64_t fused_channels,
                       const std::function<void(const side&)>& also = {}) {
    config::registry reg;
    for (const char* s : {"a", "b"})
        for (const auto& [k, v] : sets) reg.set(std::string(s) + "." + k, v, "test");
    models::apply_global_quantum(reg);
    side fused("a", reg, true);
    side hal("b", reg, false);
    const std::vector<row_case> cases = random_rows();
    fused.run(cases);
    hal.run(cases);
    sc_core::sc_start();
    ASSERT_TRUE(fused.pu.finished());
    ASSERT_TRUE(hal.pu.finished());
    ASSERT_EQ(fused.got.size(), cases.size());
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const auto want = expected_row(cases[i].rows, cases[i].width);
        EXPECT_EQ(fused.got[i], want) << "row " << i << ", fused";
        EXPECT_EQ(hal.got[i], want) << "row " << i << ", hal";
    }
    EXPECT_EQ(fused.compute.fused_channels(), fused_channels);
    EXPECT_EQ(hal.compute.fused_channels(), 0u);
    EXPECT_GT(fused.end_cycle, 0u);
    EXPECT_EQ(fused.end_cycle, hal.end_cycle);
    expect_same(fused.pu, hal.pu);
    for (std::size_t c = 0; c < 3; ++c) {
        expect_same(*fused.units[c], *hal.units[c]);
        expect_same(fused.units[c]->from_pu(), hal.units[c]->from_pu());
        expect_same(fused.units[c]->to_pu(), hal.units[c]->to_pu());
    }
    if (also) also(fused);
}

constexpr uint64_t every_channel = 3 * 5; // three channels of each of the five rows

} // namespace

TEST(pu0_rgbfil, fused_matches_hal_with_the_defaults) {
    fused_matches_hal({}, every_channel);
}

TEST(pu0_rgbfil, fused_matches_hal_when_the_input_fifo_fills) {
    // Shallow input FIFOs and co-processors on slow clocks, slower than the PU's loop: the PU
    // waits for slots.
    fused_matches_hal({{"pu0.rgbfil_r.fsl_in.depth", "2"},
                       {"pu0.rgbfil_g.fsl_in.depth", "1"},
                       {"pu0.rgbfil_b.fsl_in.depth", "3"},
                       {"pu0.rgbfil_r.clock_mhz", "10"},
                       {"pu0.rgbfil_g.clock_mhz", "8"},
                       {"pu0.rgbfil_b.clock_mhz", "12"},
                       {"pu0.pipeline", "3"}},
                      every_channel, [](const side& s) {
                          for (const auto& unit : s.units)
                              EXPECT_GT(unit->from_pu().full_stall_cycles(), 0u) << unit->name();
                      });
}

TEST(pu0_rgbfil, fused_matches_hal_off_the_pu_clock_grid) {
    // Co-processors and links on other clocks, slower FSL instructions and LMB, fractional
    // hazards: latch, readable and free times fall between the PU's cycles.
    fused_matches_hal({{"pu0.rgbfil_r.clock_mhz", "150"},
                       {"pu0.rgbfil_g.clock_mhz", "33"},
                       {"pu0.rgbfil_b.fsl_in.clock_mhz", "70"},
                       {"pu0.rgbfil_b.fsl_out.clock_mhz", "130"},
                       {"pu0.rgbfil_g.fsl_in.latency_cycles", "2"},
                       {"pu0.rgbfil_r.fsl_in.put_cycles", "3"},
                       {"pu0.rgbfil_r.fsl_out.get_cycles", "5"},
                       {"pu0.rgbfil_b.fsl_out.depth", "4"},
                       {"pu0.rgbfil_g.dsp.areg", "0"},
                       {"pu0.rgbfil_g.dsp.ctrlreg", "0"},
                       {"pu0.lmb.latency_cycles", "2"},
                       {"pu0.load_use_stall", "0.3"},
                       {"pu0.clock_mhz", "90"}},
                      every_channel, [](const side& s) {
                          // Off the grid: some PU stalls on a result are partial cycles.
                          EXPECT_GT(s.pu.stat("fsl_stall_cycles"), 0u);
                      });
}
