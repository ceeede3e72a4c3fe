// MicroBlaze PU: instruction-class costs per configuration (expected values computed here from
// timing-facts.md), LMB and M_AXI_DP access costs, FSL and interrupts through the HAL, spans,
// and temporal decoupling (same results for any quantum).
#include "models/microblaze/microblaze.hpp"

#include "models/axi/axi_interconnect.hpp"
#include "models/memory/bram.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <systemc>
#include <tuple>
#include <vector>

using lnt::models::fsl_link;
using lnt::models::fsl_word;
using lnt::models::microblaze;
using lnt::models::op;
using lnt::models::op_mix;
using lnt::models::timeline;
using sc_core::SC_NS;
using sc_core::sc_time;

namespace {

sc_time cyc(double n) {
    return sc_time(n * 10.0, SC_NS);
} // 100 MHz

struct rig {
    lnt::config::registry reg;
    std::unique_ptr<microblaze> pu;
    std::unique_ptr<lnt::models::axi_bram> stub; // M_AXI_DP must be bound
    // `axi_stub`: bind M_AXI_DP to a spare BRAM (for tests that bind nothing else).
    explicit rig(std::initializer_list<std::pair<std::string, std::string>> sets = {},
                 bool axi_stub = true) {
        for (const auto& [k, v] : sets) reg.set(k, v, "test");
        pu = std::make_unique<microblaze>("pu", lnt::config::scope(reg, "pu"));
        if (axi_stub) {
            stub = std::make_unique<lnt::models::axi_bram>("stub", scope("stub"));
            pu->dp().socket.bind(stub->socket());
        }
    }
    lnt::config::scope scope(const char* s) { return lnt::config::scope(reg, s); }
};

// ---- Instruction-class costs ------------------------------------------------------------------

// timing-facts.md "MicroBlaze", written out independently of the model.
double expected_cost(op o, unsigned pipeline, bool mul, bool barrel, bool div) {
    const bool five = pipeline == 5;
    switch (o) {
    case op::alu:
        return 1;
    case op::load:
        return five ? 1.5 : 2; // + load_use_stall 0.5 (default) in the 5-stage
    case op::store:
        return five ? 1 : 2;
    case op::mul:
        return mul ? (five ? 2 : 3) : 40; // + mul_use_stall 1 / soft_mul_cycles
    case op::bshift:
        return barrel ? (five ? 1 : 2) : 4; // soft_shift_amount 4
    case op::div:
        return div ? (five ? 34 : 35) : 100; // soft_div_cycles
    case op::branch_taken:
        return 2; // delay slot filled (delay_slot_filled 1)
    case op::branch_taken_unfilled:
        return 3;
    case op::branch_not_taken:
        return 1;
    case op::fsl_put:
        return 1;
    case op::fsl_get:
        return 2;
    }
    return 0;
}

using config_tuple = std::tuple<int, bool, bool, bool>; // pipeline, mul, barrel, div
class cost : public ::testing::TestWithParam<config_tuple> {};

TEST_P(cost, instruction_mix_costs_what_the_configuration_says) {
    const auto [pipeline, mul, barrel, div] = GetParam();
    rig r({{"pu.pipeline", std::to_string(pipeline)},
           {"pu.use_hw_mul", mul ? "true" : "false"},
           {"pu.use_barrel", barrel ? "true" : "false"},
           {"pu.use_div", div ? "true" : "false"}});
    const op_mix mix{5, 2, 1, 1, 2, 1, 1, 1}; // alu load store mul bs div bt bnt
    constexpr uint64_t times = 1001;
    double per_iteration = 0;
    for (std::size_t i = 0; i < lnt::models::op_count; ++i)
        per_iteration += mix.n[i] * expected_cost(op(i), pipeline, mul, barrel, div);
    uint64_t before = 0, after = 0;
    r.pu->run([&](microblaze& m) {
        before = m.cycle();
        m.charge(mix, times);
        m.charge(op::alu, 7);
        after = m.cycle();
    });
    sc_core::sc_start();
    EXPECT_EQ(before, 0u);
    EXPECT_EQ(after, static_cast<uint64_t>(std::floor(per_iteration * times)) + 7);
    EXPECT_EQ(r.pu->instructions(op::alu), 5 * times + 7);
    EXPECT_EQ(r.pu->instructions(op::div), times);
    EXPECT_EQ(r.pu->stat("instructions"), mix.instructions() * times + 7);
    EXPECT_EQ(r.pu->stat("cycles"), after);
    // SystemC time caught up with the firmware when it ended.
    EXPECT_EQ(sc_core::sc_time_stamp(), cyc(double(after)));
    r.reg.check_all_used();
}

INSTANTIATE_TEST_SUITE_P(configs, cost,
                         ::testing::Combine(::testing::Values(5, 3), ::testing::Bool(),
                                            ::testing::Bool(), ::testing::Bool()),
                         [](const auto& p) {
                             return "p" + std::to_string(std::get<0>(p.param)) +
                                    (std::get<1>(p.param) ? "_mul" : "_nomul") +
                                    (std::get<2>(p.param) ? "_bs" : "_nobs") +
                                    (std::get<3>(p.param) ? "_div" : "_nodiv");
                         });

TEST(cost_params, hazard_and_software_parameters_are_used) {
    rig r({{"pu.load_use_stall", "1"},
           {"pu.mul_use_stall", "2"},
           {"pu.use_barrel", "false"},
           {"pu.soft_shift_amount", "6"}});
    uint64_t loads = 0, muls = 0, shifts = 0, explicit_shift = 0;
    r.pu->run([&](microblaze& m) {
        uint64_t t = m.cycle();
        m.charge(op::load, 10);
        loads = m.cycle() - t;
        t = m.cycle();
        m.charge(op::mul, 10);
        muls = m.cycle() - t;
        t = m.cycle();
        m.charge(op::bshift, 10);
        shifts = m.cycle() - t;
        t = m.cycle();
        m.charge_shift(13, 10);
        explicit_shift = m.cycle() - t;
    });
    sc_core::sc_start();
    EXPECT_EQ(loads, 20u);  // 1 + 1 stall
    EXPECT_EQ(muls, 30u);   // 1 + 2 stall
    EXPECT_EQ(shifts, 60u); // 6 single-bit shifts each
    EXPECT_EQ(explicit_shift, 130u);
    EXPECT_EQ(r.pu->stat("hazard_stall_cycles"), 30u);
}

TEST(cost_params, fractional_stalls_accumulate_exactly) {
    rig r; // load_use_stall 0.5
    uint64_t after = 0;
    r.pu->run([&](microblaze& m) {
        for (int i = 0; i < 7; ++i) m.charge(op::load, 1); // 7 * 1.5 = 10.5
        after = m.cycle();
    });
    sc_core::sc_start();
    EXPECT_EQ(after, 10u);
    EXPECT_EQ(r.pu->stat("cycles.load"), 10u);
}

// timing-facts.md "branch taken, no delay slot / with delay slot": 3 / 2, both pipelines.
class delay_slot : public ::testing::TestWithParam<std::tuple<const char*, int>> {};

TEST_P(delay_slot, taken_branch_costs_2_filled_3_not) {
    const auto [filled, pipeline] = GetParam();
    rig r({{"pu.delay_slot_filled", filled}, {"pu.pipeline", std::to_string(pipeline)}});
    uint64_t taken = 0, not_taken = 0;
    r.pu->run([&](microblaze& m) {
        m.charge(op::branch_taken, 10);
        taken = m.cycle();
        m.charge(op::branch_not_taken, 10);
        not_taken = m.cycle() - taken;
    });
    sc_core::sc_start();
    EXPECT_EQ(taken, uint64_t(std::llround(10 * (3 - std::stod(filled)))));
    EXPECT_EQ(not_taken, 10u);
    EXPECT_EQ(r.pu->instructions(op::branch_taken), 10u) << "the slot is no extra instruction";
}

INSTANTIATE_TEST_SUITE_P(fractions, delay_slot,
                         ::testing::Combine(::testing::Values("0", "0.5", "1"),
                                            ::testing::Values(5, 3)),
                         [](const auto& p) {
                             std::string f = std::get<0>(p.param);
                             std::replace(f.begin(), f.end(), '.', '_');
                             return "filled_" + f + "_p" + std::to_string(std::get<1>(p.param));
                         });

TEST(cost_params, pipeline_is_5_or_3_and_says_so) {
    {
        rig r;
        bool listed = false;
        for (const auto& d : r.reg.declared())
            if (d.key == "pu.pipeline") listed = d.range_text == "5|3";
        EXPECT_TRUE(listed) << r.reg.describe();
    }
    lnt::config::registry reg;
    reg.set("pu.pipeline", "4", "test");
    try {
        microblaze pu("pu4", lnt::config::scope(reg, "pu"));
        FAIL() << "pipeline 4 accepted";
    } catch (const lnt::config::error& e) {
        EXPECT_NE(std::string(e.what()).find("5|3"), std::string::npos) << e.what();
    }
}

TEST(cost_params, barrel_present_ignores_the_shift_amount) {
    rig r({{"pu.pipeline", "3"}});
    uint64_t after = 0;
    r.pu->run([&](microblaze& m) {
        m.charge_shift(17, 5);
        after = m.cycle();
    });
    sc_core::sc_start();
    EXPECT_EQ(after, 10u); // 2 cycles a barrel shift in the 3-stage pipeline
}

// ---- Kernel loops and their calibration -------------------------------------------------------

// Cycles of `times` trips of `mix` at the default costs (expected_cost, 5-stage, mul, barrel).
uint64_t default_cycles(const op_mix& mix, uint64_t times) {
    double c = 0;
    for (std::size_t i = 0; i < lnt::models::op_count; ++i)
        c += mix.n[i] * expected_cost(op(i), 5, true, true, false);
    return static_cast<uint64_t>(std::llround(c * double(times)));
}

TEST(kernel_loops, a_stage_scale_scales_only_that_stages_kernel_loops) {
    rig r({{"pu.scale.S1", "2"}});
    const op_mix& vertical = lnt::models::cost_of(lnt::loop::decimate_vertical).mix;
    const op_mix& roi_sum = lnt::models::cost_of(lnt::loop::roi_sum).mix;
    // A kernel loop's report also charges its instructions per report, once.
    const op_mix& vertical_report = lnt::models::cost_of(lnt::loop::decimate_vertical).per_report;
    const op_mix& roi_sum_report = lnt::models::cost_of(lnt::loop::roi_sum).per_report;
    const op_mix& copy = lnt::models::cost_of(lnt::models::firmware_loop::copy_element).mix;
    uint64_t s1 = 0, s2 = 0, firmware = 0, mix = 0;
    r.pu->run([&](microblaze& m) {
        uint64_t t = m.cycle();
        const auto lap = [&] {
            const uint64_t d = m.cycle() - t;
            t = m.cycle();
            return d;
        };
        m.loop(lnt::loop::decimate_vertical, 10);
        s1 = lap();
        m.loop(lnt::loop::roi_sum, 10);
        s2 = lap();
        m.loop(lnt::models::firmware_loop::copy_element, 10);
        firmware = lap();
        m.charge(vertical, 10);
        mix = lap();
    });
    sc_core::sc_start();
    // A report's half-cycle load stalls carry over to the next lap: within a cycle.
    EXPECT_NEAR(double(s1),
                2.0 * double(default_cycles(vertical, 10) + default_cycles(vertical_report, 1)),
                1.0);
    EXPECT_NEAR(double(s2), double(default_cycles(roi_sum, 10) + default_cycles(roi_sum_report, 1)),
                1.0);
    EXPECT_EQ(firmware, default_cycles(copy, 10));
    EXPECT_EQ(mix, default_cycles(vertical, 10)) << "the firmware's own mixes are not scaled";
    EXPECT_EQ(r.pu->instructions(op::alu),
              10u * (2 * vertical[op::alu] + roi_sum[op::alu] + copy[op::alu]) +
                  vertical_report[op::alu] + roi_sum_report[op::alu])
        << "a scale changes cycles, not instructions";
}

TEST(kernel_loops, only_the_pus_kernel_stages_have_scales_and_run) {
    lnt::config::registry reg;
    reg.set("pu.scale.S9", "1.5", "test");
    reg.set("pu.scale.S2", "1.5", "test");
    microblaze pu("pu", lnt::config::scope(reg, "pu"), {1, 9});
    lnt::models::axi_bram stub("stub", lnt::config::scope(reg, "stub"));
    pu.dp().socket.bind(stub.socket());
    std::vector<std::string> scales;
    for (const auto& d : reg.declared())
        if (d.key.rfind("pu.scale.", 0) == 0) scales.push_back(d.key);
    EXPECT_EQ(scales, (std::vector<std::string>{"pu.scale.S1", "pu.scale.S9"}));
    try {
        reg.check_all_used();
        FAIL() << "a scale for a stage the PU does not run was accepted";
    } catch (const lnt::config::error& e) {
        EXPECT_NE(std::string(e.what()).find("pu.scale.S2"), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find("pu.scale.S9"), std::string::npos) << e.what();
    }
    std::string message;
    pu.run([&](microblaze& m) {
        m.loop(lnt::loop::ground_pixel, 1);
        try {
            m.loop(lnt::loop::roi_sum, 1);
        } catch (const lnt::models::firmware_error& e) {
            message = e.what();
        }
    });
    sc_core::sc_start();
    EXPECT_NE(message.find("roi_sum belongs to S2"), std::string::npos) << message;
}

// ---- LMB --------------------------------------------------------------------------------------

class lmb_cost : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(lmb_cost, loads_and_stores_cost_the_class_plus_extra_latency) {
    const auto [pipeline, latency] = GetParam();
    rig r({{"pu.pipeline", std::to_string(pipeline)},
           {"pu.lmb.latency_cycles", std::to_string(latency)}});
    uint32_t w = 0, b = 0, h = 0;
    uint64_t stores = 0, loads = 0;
    r.pu->run([&](microblaze& m) {
        m.lmb_store32(0x100, 0x11223344);
        m.lmb_store16(0x104, 0xBEEF);
        m.lmb_store8(0x107, 0x5A);
        m.lmb_store32(0xFFFC, 1); // last word of 64 KB
        stores = m.cycle();
        w = m.lmb_load32(0x100);
        b = m.lmb_load8(0x101);
        h = m.lmb_load16(0x102);
        m.lmb_load32(0x104);
        loads = m.cycle() - stores;
    });
    sc_core::sc_start();
    EXPECT_EQ(w, 0x11223344u);
    EXPECT_EQ(b, 0x33u); // little-endian byte lanes
    EXPECT_EQ(h, 0x1122u);
    uint32_t word = 0;
    r.pu->lmb().peek(0x104, &word, 4);
    EXPECT_EQ(word, 0x5A00BEEFu);
    const double extra = latency - 1;
    const double store = (pipeline == 5 ? 1 : 2) + extra;
    const double load = (pipeline == 5 ? 1.5 : 2) + extra;
    EXPECT_EQ(stores, static_cast<uint64_t>(4 * store));
    EXPECT_EQ(loads, static_cast<uint64_t>(4 * load));
    EXPECT_EQ(r.pu->stat("lmb_accesses"), 8u);
}

INSTANTIATE_TEST_SUITE_P(configs, lmb_cost,
                         ::testing::Combine(::testing::Values(5, 3), ::testing::Values(1, 2)),
                         [](const auto& p) {
                             return "p" + std::to_string(std::get<0>(p.param)) + "_lat" +
                                    std::to_string(std::get<1>(p.param));
                         });

TEST(lmb, out_of_range_access_names_the_address) {
    rig r({{"pu.lmb.size_bytes", "32768"}});
    std::string message;
    r.pu->run([&](microblaze& m) {
        m.lmb_store32(0x7FFC, 1); // inside
        try {
            m.lmb_load32(0x8000);
        } catch (const lnt::models::bus_error& e) {
            message = e.what();
        }
    });
    sc_core::sc_start();
    EXPECT_NE(message.find("0x8000"), std::string::npos) << message;
    EXPECT_NE(message.find("pu"), std::string::npos) << message;
}

TEST(lmb, unaligned_access_is_a_firmware_error) {
    rig r;
    std::string message;
    r.pu->run([&](microblaze& m) {
        try {
            m.lmb_load32(0x102);
        } catch (const lnt::models::firmware_error& e) {
            message = e.what();
        }
    });
    sc_core::sc_start();
    EXPECT_NE(message.find("unaligned 32-bit LMB access at 0x102"), std::string::npos) << message;
}

TEST(lmb, views_serve_the_kernels) {
    rig r;
    uint32_t sum = 0;
    uint64_t cycles = 0;
    r.pu->run([&](microblaze& m) {
        const lnt::models::lmb_view<uint16_t> v{&m, 0x200};
        for (std::size_t i = 0; i < 10; ++i) v.store(i, uint16_t(i * 3));
        for (std::size_t i = 0; i < 10; ++i) sum += v.load(i);
        cycles = m.cycle();
    });
    sc_core::sc_start();
    EXPECT_EQ(sum, 135u);
    EXPECT_EQ(cycles, 10u * 1 + 10u * 3 / 2); // stores 1, loads 1.5 (5-stage)
}

// ---- M_AXI_DP ---------------------------------------------------------------------------------

TEST(axi, single_accesses_cost_the_round_trip_and_serialise) {
    rig r({}, false);
    lnt::models::axi_bram bram("bram", r.scope("bram")); // 2-cycle controller (default)
    r.pu->dp().socket.bind(bram.socket());
    uint64_t one_store = 0, ten_loads = 0;
    uint32_t v = 0;
    uint16_t h = 0;
    r.pu->run([&](microblaze& m) {
        m.axi_store32(0x40, 0xCAFEF00D);
        one_store = m.cycle();
        const uint64_t t = m.cycle();
        for (int i = 0; i < 9; ++i) v = m.axi_load32(0x40);
        h = m.axi_load16(0x42);
        ten_loads = m.cycle() - t;
    });
    sc_core::sc_start();
    EXPECT_EQ(v, 0xCAFEF00Du);
    EXPECT_EQ(h, 0xCAFEu);
    // issue 2 + BRAM controller 2 + response 1; the store waits for its response too.
    EXPECT_EQ(one_store, 5u);
    EXPECT_EQ(ten_loads, 50u); // one outstanding: no overlap
    EXPECT_EQ(r.pu->stat("axi_reads"), 10u);
    EXPECT_EQ(r.pu->stat("axi_writes"), 1u);
    EXPECT_EQ(r.pu->stat("axi_stall_cycles"), 11u * 4);
}

TEST(axi, through_the_crossbar_a_single_access_takes_6_to_9_cycles) {
    rig r({}, false);
    lnt::models::axi_interconnect xbar("xbar", r.scope("xbar"), 1, 1);
    lnt::models::axi_bram bram("bram", r.scope("bram"));
    xbar.map(0, 0x40000000, 0x8000, "bram");
    r.pu->dp().socket.bind(xbar.master_port(0));
    xbar.slave_port(0).bind(bram.socket());
    uint64_t load = 0, store = 0;
    r.pu->run([&](microblaze& m) {
        m.charge_cycles(100); // away from time 0
        uint64_t t = m.cycle();
        m.axi_load32(0x40000010);
        load = m.cycle() - t;
        m.charge_cycles(100);
        t = m.cycle();
        m.axi_store32(0x40000010, 5);
        store = m.cycle() - t;
    });
    sc_core::sc_start();
    // timing-facts.md: M_AXI_DP single load/store about 6-9 cycles (estimate).
    EXPECT_GE(load, 6u);
    EXPECT_LE(load, 9u);
    EXPECT_GE(store, 6u);
    EXPECT_LE(store, 9u);
}

TEST(axi, block_helpers_cost_the_loop_of_single_accesses) {
    rig r({}, false);
    lnt::models::axi_bram bram("bram", r.scope("bram"));
    r.pu->dp().socket.bind(bram.socket());
    std::vector<uint32_t> src(16);
    for (uint32_t i = 0; i < 16; ++i) src[i] = 0x1000 + i;
    bram.poke(0, src.data(), 64);
    uint64_t to_lmb = 0, bytes_read = 0;
    std::vector<uint8_t> local(8);
    r.pu->run([&](microblaze& m) {
        m.axi_to_lmb(0, 0x300, 64);
        to_lmb = m.cycle();
        const uint64_t t = m.cycle();
        m.axi_read_block(4, local.data(), 8, 1); // 8 byte loads
        bytes_read = m.cycle() - t;
    });
    sc_core::sc_start();
    std::vector<uint32_t> copied(16);
    r.pu->lmb().peek(0x300, copied.data(), 64);
    EXPECT_EQ(copied, src);
    EXPECT_EQ(local[0], 0x01);
    EXPECT_EQ(local[1], 0x10);
    // Per word: AXI load 5 + LMB store 1 + copy_element (measured: 2 ALU and a taken branch
    // whose delay slot mb-gcc leaves unfilled, 3).
    EXPECT_EQ(to_lmb, 16u * (5 + 1 + 5));
    EXPECT_EQ(bytes_read, 8u * (5 + 5));
}

TEST(axi, polling_a_register_costs_each_round) {
    // No crossbar between the PU and the BRAM synchronises each read to its time, so the
    // quantum bounds how late the PU sees the device's write: one cycle here.
    rig r({{"sim.quantum_ns", "10"}}, false);
    lnt::models::axi_bram bram("bram", r.scope("bram"));
    r.pu->dp().socket.bind(bram.socket());
    uint64_t done = 0;
    sc_core::sc_spawn(
        [&] {
            sc_core::wait(cyc(100));
            const uint32_t one = 1;
            bram.poke(0x10, &one, 4); // the "device" sets its status bit
        },
        "device");
    r.pu->run([&](microblaze& m) {
        m.poll32(0x10, 1, 1);
        done = m.cycle();
    });
    sc_core::sc_start();
    // Rounds of 5 (load) + 5 (and, xor, a taken branch with nothing for its delay slot: 3); the
    // first read at or after 100 succeeds.
    EXPECT_GE(done, 100u);
    EXPECT_LE(done, 100u + 2 * 10);
    EXPECT_EQ(done % 10, 0u);
}

// ---- FSL --------------------------------------------------------------------------------------

TEST(fsl, put_and_get_through_the_hal_with_a_coprocessor) {
    rig r;
    fsl_link to_cp("to_cp", r.scope("to_cp")), from_cp("from_cp", r.scope("from_cp"));
    r.pu->connect_fsl_master(0, to_cp);
    r.pu->connect_fsl_slave(0, from_cp);
    sc_core::sc_spawn(
        [&] {
            timeline t;
            for (int i = 0; i < 8; ++i) {
                const fsl_word w = to_cp.get(t);
                t.advance(cyc(10)); // the co-processor's work
                from_cp.put({w.data * 2, w.control}, t);
            }
        },
        "coprocessor");
    std::vector<fsl_word> got;
    bool empty_get = true;
    r.pu->run([&](microblaze& m) {
        fsl_word w;
        empty_get = m.nget(0, w);
        for (uint32_t i = 0; i < 8; ++i) m.put(0, i + 1, i == 7);
        for (int i = 0; i < 8; ++i) got.push_back(m.get(0));
    });
    sc_core::sc_start();
    EXPECT_FALSE(empty_get);
    ASSERT_EQ(got.size(), 8u);
    for (uint32_t i = 0; i < 8; ++i) EXPECT_EQ(got[i], (fsl_word{2 * (i + 1), i == 7}));
    EXPECT_EQ(r.pu->instructions(op::fsl_put), 8u);
    EXPECT_EQ(r.pu->instructions(op::fsl_get), 9u);
    EXPECT_GT(r.pu->stat("fsl_stall_cycles"), 0u); // waited for the co-processor
}

// Two PUs, each feeding its own FSL link of depth 4 (la, lb): one with put_stream, the other
// with the loop of charges and puts it stands for.
struct depth_four_links {
    lnt::config::registry reg;
    depth_four_links() {
        reg.set("la.depth", "4", "test");
        reg.set("lb.depth", "4", "test");
    }
    lnt::config::scope scope(const char* s) { return lnt::config::scope(reg, s); }
};
struct two_feeders : depth_four_links {
    microblaze a{"pa", scope("pa")}, b{"pb", scope("pb")};
    lnt::models::axi_bram sa{"sa", scope("sa")}, sb{"sb", scope("sb")};
    fsl_link la{"la", scope("la")}, lb{"lb", scope("lb")};
    two_feeders() {
        a.dp().socket.bind(sa.socket());
        b.dp().socket.bind(sb.socket());
    }
};

// A reader that takes a word at most every 12 cycles, into `got`.
std::function<void()> slow_reader(fsl_link& l, std::vector<uint32_t>& got) {
    return [&l, &got, free = sc_time()]() mutable {
        sc_time taken;
        got.push_back(l.take(free, taken).data);
        free = taken + cyc(12);
    };
}

// The two PUs' time, instructions and cycles by class, and stalls are the same.
void expect_same_charges(microblaze& a, microblaze& b) {
    for (const char* stat : {"fsl_stall_cycles", "busy_cycles", "stall_cycles", "instructions"})
        EXPECT_EQ(a.stat(stat), b.stat(stat)) << stat;
    for (std::size_t i = 0; i < lnt::models::op_count; ++i) {
        const op o = static_cast<op>(i);
        EXPECT_EQ(a.instructions(o), b.instructions(o)) << lnt::models::op_name(o);
        const std::string cycles = std::string("cycles.") + lnt::models::op_name(o);
        EXPECT_EQ(a.stat(cycles), b.stat(cycles)) << cycles;
    }
}

TEST(fsl, put_stream_is_the_loop_of_charges_and_puts_it_stands_for) {
    // Two PUs, each feeding a reader that takes a word at most every 12 cycles (so the FIFO of
    // depth 4 fills and puts stall): one with put_stream, one with the loop it replaces. Their
    // times, instruction counts and stalls must be identical.
    two_feeders f;
    auto &a = f.a, &b = f.b;
    auto &la = f.la, &lb = f.lb;
    std::vector<uint32_t> got_a, got_b;
    la.attach_reader(slow_reader(la, got_a));
    lb.attach_reader(slow_reader(lb, got_b));
    a.connect_fsl_master(0, la);
    b.connect_fsl_master(0, lb);
    std::vector<uint32_t> words(40);
    for (uint32_t i = 0; i < 40; ++i) words[i] = i * 3 + 1;
    const lnt::models::op_mix trip{3, 2, 0, 0, 1, 0, 0, 0}; // 1.5-cycle loads: fractions too
    uint64_t end_a = 0, end_b = 0;
    a.run([&](microblaze& m) {
        m.put_stream(0, words.data(), words.size(), trip);
        end_a = m.cycle();
    });
    b.run([&](microblaze& m) {
        for (uint32_t w : words) {
            m.charge(trip);
            m.put(0, w);
        }
        end_b = m.cycle();
    });
    sc_core::sc_start();
    EXPECT_EQ(got_a, words);
    EXPECT_EQ(got_b, words);
    EXPECT_EQ(end_a, end_b);
    EXPECT_GT(a.stat("fsl_stall_cycles"), 0u);
    expect_same_charges(a, b);
    EXPECT_EQ(la.full_stall_cycles(), lb.full_stall_cycles());
}

// put_stream to a reader that takes bursts (a co-processor's FSM, fsl_link::put_burst) against
// the loop of charges and puts it stands for, word by word: the same words, times, counts and
// stalls, with a FIFO that fills within a burst (depth 4, a reader taking a word every 12 cycles
// at most), and with a fault planted on the link (the burst path stands aside until it fires).
void burst_matches_the_loop(bool fault) {
    two_feeders f;
    auto &a = f.a, &b = f.b;
    auto &la = f.la, &lb = f.lb;
    std::vector<uint32_t> got_a, got_b;
    std::vector<std::size_t> bursts;
    auto reader_a = slow_reader(la, got_a); // one reader (and its state) for both paths
    la.attach_reader([&] { reader_a(); });
    la.attach_burst_reader([&](std::size_t n) {
        bursts.push_back(n);
        for (std::size_t k = 0; k < n; ++k) reader_a();
    });
    lb.attach_reader(slow_reader(lb, got_b));
    std::vector<std::string> flips_a, flips_b;
    if (fault) {
        la.plant_flip(13, 5,
                      [&](const std::string& what, const sc_time&) { flips_a.push_back(what); });
        lb.plant_flip(13, 5,
                      [&](const std::string& what, const sc_time&) { flips_b.push_back(what); });
    }
    a.connect_fsl_master(0, la);
    b.connect_fsl_master(0, lb);
    std::vector<uint32_t> words(40);
    for (uint32_t i = 0; i < 40; ++i) words[i] = i * 3 + 1;
    const lnt::models::op_mix trip{3, 2, 0, 0, 1, 0, 0, 0}; // 1.5-cycle loads: fractions too
    uint64_t end_a = 0, end_b = 0;
    a.run([&](microblaze& m) {
        m.put_stream(0, words.data(), 17, trip); // bursts of 4 and a last one of 1
        m.put_stream(0, words.data() + 17, words.size() - 17, trip);
        end_a = m.cycle();
    });
    b.run([&](microblaze& m) {
        for (uint32_t w : words) {
            m.charge(trip);
            m.put(0, w);
        }
        end_b = m.cycle();
    });
    sc_core::sc_start();
    EXPECT_EQ(got_a, got_b);
    EXPECT_EQ(flips_a, flips_b);
    EXPECT_EQ(flips_a.size(), fault ? 1u : 0u);
    std::vector<uint32_t> sent = words;
    if (fault) sent[13] ^= 1u << 5;
    EXPECT_EQ(got_a, sent);
    // Without a fault every word goes in bursts of at most the depth; with one, only the words
    // after it does (the second put_stream's).
    std::size_t in_bursts = 0;
    for (const std::size_t n : bursts) {
        EXPECT_LE(n, 4u);
        in_bursts += n;
    }
    EXPECT_EQ(in_bursts, fault ? words.size() - 17 : words.size());
    EXPECT_EQ(end_a, end_b);
    EXPECT_GT(la.full_stall_cycles(), 0u);
    expect_same_charges(a, b);
    for (const char* stat : {"words", "full_stall_cycles", "empty_stall_cycles", "transactions",
                             "bytes", "stall_cycles"})
        EXPECT_EQ(la.stat(stat), lb.stat(stat)) << stat;
}

TEST(fsl, put_stream_in_bursts_is_the_loop_of_charges_and_puts) {
    burst_matches_the_loop(false);
}

TEST(fsl, put_stream_with_a_fault_planted_is_the_loop_of_charges_and_puts) {
    burst_matches_the_loop(true);
}

TEST(fsl, unconnected_port_is_a_firmware_error) {
    rig r;
    std::string message;
    r.pu->run([&](microblaze& m) {
        try {
            m.put(3, 1);
        } catch (const lnt::models::firmware_error& e) {
            message = e.what();
        }
    });
    sc_core::sc_start();
    EXPECT_NE(message.find("FSL master port 3"), std::string::npos) << message;
}

// ---- Interrupts -------------------------------------------------------------------------------

TEST(interrupt, wait_wakes_on_the_irq_input) {
    rig r;
    sc_core::sc_signal<bool> line("line");
    r.pu->irq.bind(line);
    sc_core::sc_spawn(
        [&] {
            sc_core::wait(cyc(250));
            line.write(true);
        },
        "device");
    uint64_t woke = 0, after = 0;
    r.pu->run([&](microblaze& m) {
        m.charge_cycles(20); // local time ahead, then sleep
        woke = m.wait_interrupt();
        after = m.cycle();
    });
    sc_core::sc_start();
    EXPECT_EQ(woke, 253u); // 250 + irq_entry_cycles 3
    EXPECT_EQ(after, 253u);
    EXPECT_EQ(r.pu->stat("irq_waits"), 1u);
    EXPECT_EQ(r.pu->stat("wait_cycles"), 230u);
}

// A firmware that waits for work forever (as the variants' do): `cycles` is where its last work
// ended, the cycle it went to sleep, though the firmware never returns.
TEST(interrupt, cycles_is_where_a_firmware_asleep_at_the_end_stopped) {
    rig r;
    r.pu->run([&](microblaze& m) {
        m.charge_cycles(20);
        m.wait_interrupt(); // none comes
    });
    sc_core::sc_start();
    EXPECT_EQ(r.pu->stat("cycles"), 20u);
    EXPECT_EQ(r.pu->stat("irq_waits"), 0u);
}

TEST(interrupt, a_raise_before_the_wait_is_latched) {
    rig r;
    sc_core::sc_spawn(
        [&] {
            sc_core::wait(cyc(50));
            r.pu->raise_interrupt();
        },
        "device");
    uint64_t woke = 0, second = 0;
    r.pu->run([&](microblaze& m) {
        m.charge_cycles(200);
        woke = m.wait_interrupt(); // raised at 50: pending
        m.charge_cycles(10);
        m.sync(); // SystemC time at 213
        // Second interrupt, raised by a decoupled raiser 40 cycles ahead of SystemC time.
        sc_core::sc_spawn([&] { r.pu->raise_interrupt(cyc(40)); }, "late_device");
        second = m.wait_interrupt();
    });
    sc_core::sc_start();
    EXPECT_EQ(woke, 203u);
    EXPECT_EQ(second, 213u + 40u + 3u);
}

// ---- Spans ------------------------------------------------------------------------------------

TEST(spans, record_start_and_end_cycles) {
    rig r;
    std::vector<lnt::models::span_record> got;
    r.pu->run([&](microblaze& m) {
        m.charge_cycles(5);
        EXPECT_EQ(m.begin_span("S2"), 5u);
        m.charge(op::alu, 100);
        m.begin_span("S2.hist");
        m.charge(op::branch_taken, 10);
        got.push_back(m.end_span());
        got.push_back(m.end_span());
    });
    sc_core::sc_start();
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].name, "S2.hist");
    EXPECT_EQ(got[0].start_cycle, 105u);
    EXPECT_EQ(got[0].end_cycle, 125u);
    EXPECT_EQ(got[1].name, "S2");
    EXPECT_EQ(got[1].start_cycle, 5u);
    EXPECT_EQ(got[1].end_cycle, 125u);
    EXPECT_EQ(r.pu->spans_closed(), 2u);
}

// ---- Quantum ----------------------------------------------------------------------------------

struct outcome {
    uint64_t end_cycle = 0;
    uint64_t checksum = 0;
    uint64_t woke = 0;
    uint64_t fsl_stall = 0;
    uint64_t nget_failures = 0;
    bool operator==(const outcome& o) const {
        return end_cycle == o.end_cycle && checksum == o.checksum && woke == o.woke &&
               fsl_stall == o.fsl_stall && nget_failures == o.nget_failures;
    }
};

// A PU, a co-processor on FSL, a BRAM behind the crossbar and an interrupt, with the given
// quantum. Runs in its own (forked) process because SystemC cannot restart.
outcome scenario(int quantum_ns) {
    rig r({{"sim.quantum_ns", std::to_string(quantum_ns)}}, false);
    lnt::models::axi_interconnect xbar("xbar", r.scope("xbar"), 1, 1);
    lnt::models::axi_bram bram("bram", r.scope("bram"));
    xbar.map(0, 0x40000000, 0x8000, "bram");
    r.pu->dp().socket.bind(xbar.master_port(0));
    xbar.slave_port(0).bind(bram.socket());
    fsl_link to_cp("to_cp", r.scope("to_cp")), from_cp("from_cp", r.scope("from_cp"));
    r.pu->connect_fsl_master(0, to_cp);
    r.pu->connect_fsl_slave(0, from_cp);
    sc_core::sc_signal<bool> line("line");
    r.pu->irq.bind(line);
    sc_core::sc_spawn(
        [&] {
            timeline t;
            for (int i = 0; i < 20; ++i) {
                const fsl_word w = to_cp.get(t);
                t.advance(cyc(60 + 13 * (i % 5))); // slower than the PU: FIFOs fill
                from_cp.put({w.data * w.data + 1, false}, t);
            }
        },
        "coprocessor");
    sc_core::sc_spawn(
        [&] {
            sc_core::wait(cyc(1500));
            line.write(true);
        },
        "device");
    outcome out;
    r.pu->run([&](microblaze& m) {
        const op_mix work{6, 1, 1, 1, 1, 0, 1, 1};
        for (uint32_t i = 0; i < 20; ++i) {
            m.charge(work, 1 + i % 2);
            m.axi_store32(0x40000000 + 4 * i, i * 7);
            m.put(0, i);
        }
        for (int i = 0; i < 20; ++i) {
            fsl_word w;
            if (i % 2)
                w = m.get(0);
            else
                while (!m.nget(0, w)) m.charge(op::branch_taken);
            out.checksum = out.checksum * 31 + w.data;
        }
        out.woke = m.wait_interrupt();
        std::vector<uint32_t> back(20);
        m.axi_read_block(0x40000000, back.data(), 80);
        for (uint32_t v : back) out.checksum = out.checksum * 31 + v;
        m.charge(op::alu, 1000000); // a long compute: one local-time step, no per-op wait
        out.end_cycle = m.cycle();
    });
    sc_core::sc_start();
    out.fsl_stall = r.pu->stat("fsl_stall_cycles");
    out.nget_failures = from_cp.stat("nget_failures");
    return out;
}

outcome run_forked(int quantum_ns) {
    int fds[2];
    if (pipe(fds) != 0) return {};
    const pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        outcome o{};
        try {
            o = scenario(quantum_ns);
        } catch (...) {
            _exit(2);
        }
        const bool ok = write(fds[1], &o, sizeof o) == static_cast<ssize_t>(sizeof o);
        _exit(ok ? 0 : 3);
    }
    close(fds[1]);
    outcome o{};
    const ssize_t n = read(fds[0], &o, sizeof o);
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_EQ(n, static_cast<ssize_t>(sizeof o)) << "quantum " << quantum_ns << " ns";
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "quantum " << quantum_ns;
    return o;
}

TEST(quantum, results_and_cycle_counts_do_not_depend_on_the_quantum) {
    // Stated bound: identical. Every interaction (FSL, crossbar, interrupt) is resolved on
    // local timestamps, so the quantum only changes how often threads yield.
    const outcome fine = run_forked(10), mid = run_forked(500), coarse = run_forked(100000);
    EXPECT_GT(fine.end_cycle, 1000000u);
    EXPECT_GE(fine.woke, 1503u);
    EXPECT_GT(fine.fsl_stall, 0u);     // the PU did wait for the co-processor
    EXPECT_GT(fine.nget_failures, 0u); // and polled in vain
    EXPECT_TRUE(fine == mid) << fine.end_cycle << " vs " << mid.end_cycle;
    EXPECT_TRUE(fine == coarse) << fine.end_cycle << " vs " << coarse.end_cycle;
}

} // namespace
