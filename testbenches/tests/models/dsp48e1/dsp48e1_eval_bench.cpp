// Nanoseconds per slice::eval() for a few representative configurations: what co-processor
// models pay per DSP operation. Not a test; run it by hand on a quiet machine:
//
//   dsp48e1_eval_bench [calls per configuration, default 10000000] [repetitions, default 5]
//                      [only this configuration, 0-based, for profiling]
//
// Each configuration cycles through 256 precomputed random inputs (so no call sees a constant
// operand), once for a caller that reads P only and once for one that keeps all the outputs,
// and reports the fastest of the repetitions in wall-clock time and in this thread's CPU time
// (which leaves out the time other processes on a shared machine take the core). The checksum
// is the same for every build of a correct model.
#include "models/dsp48e1/dsp48e1.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <utility>
#include <vector>

namespace d = lnt::models::dsp48e1;

namespace {

double thread_ns() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) * 1e9 + static_cast<double>(t.tv_nsec);
}

struct config {
    const char* name;
    d::attributes attr;
    d::inputs op; // controls; the data ports are drawn at random
};

d::attributes alu_only(d::simd_mode m) {
    d::attributes at;
    at.use_mult = d::mult_usage::none;
    at.mreg = 0;
    at.use_simd = m;
    return at;
}

d::attributes no_registers(d::attributes at) {
    at.areg = at.breg = at.acascreg = at.bcascreg = 0;
    at.creg = at.dreg = at.adreg = at.mreg = at.preg = 0;
    at.inmodereg = at.opmodereg = at.alumodereg = at.carryinreg = at.carryinselreg = 0;
    return at;
}

d::inputs controls(uint8_t opmode, uint8_t alumode, uint8_t inmode = 0) {
    d::inputs in;
    in.opmode = opmode;
    in.alumode = alumode;
    in.inmode = inmode;
    return in;
}

std::vector<config> configs() {
    namespace op = d::opmode;
    std::vector<config> c;
    c.push_back({"TWO24 add C + A:B, no registers", no_registers(alu_only(d::simd_mode::two24)),
                 controls(op::x_ab | op::z_c, d::alumode::add)});
    c.push_back({"FOUR12 subtract P - A:B (accumulate)", alu_only(d::simd_mode::four12),
                 controls(op::x_ab | op::z_p, d::alumode::subtract)});
    c.push_back({"ONE48 accumulate P + C", alu_only(d::simd_mode::one48),
                 controls(op::y_c | op::z_p, d::alumode::add)});
    c.push_back(
        {"multiply A*B, default attributes", d::attributes{}, controls(op::m, d::alumode::add)});
    c.push_back({"MACC P + A*B, default attributes", d::attributes{},
                 controls(op::m | op::z_p, d::alumode::add)});
    d::attributes pd;
    pd.use_pattern_detect = true;
    pd.pattern = 0;
    pd.mask = 0xFFFF;
    c.push_back({"MACC P + A*B, pattern detect", pd, controls(op::m | op::z_p, d::alumode::add)});
    d::attributes pre;
    pre.use_dport = true;
    c.push_back({"(D + A)*B + C, pre-adder", pre,
                 controls(op::m | op::z_c, d::alumode::add, d::inmode::d_en)});
    return c;
}

} // namespace

// sc_main, not main: the models pull in libsystemc, whose main calls sc_main.
extern "C" int sc_main(int argc, char** argv) {
    const uint64_t calls = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 10000000;
    const int reps = argc > 2 ? std::atoi(argv[2]) : 5;
    const int only = argc > 3 ? std::atoi(argv[3]) : -1;
    int index = -1;
    std::printf("ns per eval()                           P read        all outputs kept\n"
                "                                       wall    CPU      wall    CPU\n");
    std::mt19937_64 rng(1);
    uint64_t sink = 0;
    for (const config& c : configs()) {
        if (++index != only && only >= 0) continue;
        std::vector<d::inputs> ops(256, c.op);
        for (d::inputs& in : ops) {
            in.a = static_cast<uint32_t>(rng()) & 0x3FFFFFFF;
            in.b = static_cast<uint32_t>(rng()) & 0x3FFFF;
            in.c = rng() & d::mask48;
            in.d = static_cast<uint32_t>(rng()) & 0x1FFFFFF;
            in.carryin = rng() & 1;
        }
        d::slice s(c.attr);
        // Fastest of the repetitions of `calls` evaluations, wall-clock and CPU time.
        const auto measure = [&](auto use) {
            double wall = 1e30, cpu = 1e30;
            for (int r = 0; r < reps; ++r) {
                const double c0 = thread_ns();
                const auto t0 = std::chrono::steady_clock::now();
                for (uint64_t i = 0; i < calls; ++i) sink += use(s.eval(ops[i & 255]));
                const auto t1 = std::chrono::steady_clock::now();
                const double n = static_cast<double>(calls);
                cpu = std::min(cpu, (thread_ns() - c0) / n);
                wall =
                    std::min(wall, std::chrono::duration<double, std::nano>(t1 - t0).count() / n);
            }
            return std::pair{wall, cpu};
        };
        // A caller that reads P only, and one that keeps all the outputs.
        const auto p_only = measure([](const d::outputs& o) { return o.p; });
        std::vector<d::outputs> kept(256);
        uint64_t n = 0;
        const auto all = measure([&](const d::outputs& o) {
            kept[n++ & 255] = o;
            return uint64_t{0};
        });
        for (const d::outputs& o : kept) sink += o.p + o.carryout + o.patterndetect;
        std::printf("%-38s %6.2f %6.2f   %6.2f %6.2f\n", c.name, p_only.first, p_only.second,
                    all.first, all.second);
    }
    std::printf("(checksum %llx)\n", static_cast<unsigned long long>(sink));
    return 0;
}
