// The DSP48E1 model against a second implementation: yosys's simulation model of the primitive
// (cells_sim.v, module DSP48E1), Verilated with one instance per configuration of
// oracle_configs.txt (cmake/verilator_dsp48e1.cmake). Every cycle every instance gets its ports,
// and every output of the model is compared with yosys's before the clock edge.
//
// Two kinds of stimulus: random legal operations issued through `pipeline` (inputs aligned so
// each operation's operands meet at P), and streams where every port, clock enable and reset
// takes a random value every cycle. Both are legal for UG369: a candidate the model rejects as
// `illegal` (in this cycle or by what it leaves in the registers for the next) is redrawn; yosys
// would `$fatal` on most of them. Where yosys's model has no answer the comparison skips that
// output: CARRYOUT bits the model reports invalid (yosys: X); MULTSIGNOUT where the model has no
// multiplier (yosys computes a product anyway, Xilinx's unisim model gives 0), an undefined M
// (yosys: X) or MACC extend behind it (yosys ignores MULTSIGNIN); OVERFLOW/UNDERFLOW with
// PREG = 0 (yosys: X). MULTSIGNIN is held at 1, what yosys's Y multiplexer assumes in MACC
// extend.
//
// LNT_DSP48E1_DIFF_CYCLES=<n> sets the cycles per test (default 10000, times the 25
// configurations), LNT_DSP48E1_DIFF_SEED=<n> the seed; scripts/dsp48e1-diff-bench.sh runs millions.
#include "models/dsp48e1/dsp48e1.hpp"
#include "models/dsp48e1/dsp48e1_pipeline.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#ifndef LNT_DSP48E1_ORACLE_MISSING
#include "Vdsp48e1_oracle.h"
#include "verilated.h"
#endif

namespace d = lnt::models::dsp48e1;

namespace {

struct config {
    std::string name;
    d::attributes attr;
    int from = -1; // cascade inputs from this instance's outputs
};

// The `PARAM=VALUE` words of oracle_configs.txt as the model's attributes.
d::attributes parse_attributes(const std::string& name, const std::vector<std::string>& words,
                               int& from, const std::vector<config>& earlier) {
    d::attributes at;
    const std::map<std::string, unsigned*> regs = {{"AREG", &at.areg},
                                                   {"BREG", &at.breg},
                                                   {"ACASCREG", &at.acascreg},
                                                   {"BCASCREG", &at.bcascreg},
                                                   {"CREG", &at.creg},
                                                   {"DREG", &at.dreg},
                                                   {"ADREG", &at.adreg},
                                                   {"MREG", &at.mreg},
                                                   {"PREG", &at.preg},
                                                   {"INMODEREG", &at.inmodereg},
                                                   {"OPMODEREG", &at.opmodereg},
                                                   {"ALUMODEREG", &at.alumodereg},
                                                   {"CARRYINREG", &at.carryinreg},
                                                   {"CARRYINSELREG", &at.carryinselreg}};
    const auto fail = [&](const std::string& why) {
        throw std::runtime_error("oracle_configs.txt: " + name + ": " + why);
    };
    const auto hex48 = [&](const std::string& v) {
        if (v.rfind("48'h", 0) != 0) fail("PATTERN/MASK must be written 48'h...");
        return std::stoull(v.substr(4), nullptr, 16);
    };
    const auto one_of = [&](const std::string& key, const std::string& v, const auto& values) {
        const auto it = values.find(v);
        if (it == values.end()) fail(key + "=" + v + " is not a value the differential test takes");
        return it->second;
    };
    using d::input_source, d::mult_usage, d::simd_mode;
    for (const std::string& w : words) {
        const auto eq = w.find('=');
        if (eq == std::string::npos) fail("'" + w + "' is not PARAM=VALUE");
        const std::string key = w.substr(0, eq), v = w.substr(eq + 1);
        const auto src = [&] {
            return one_of(
                key, v,
                std::map<std::string, input_source>(
                    {{"DIRECT", input_source::direct}, {"CASCADE", input_source::cascade}}));
        };
        if (auto r = regs.find(key); r != regs.end())
            *r->second = std::stoul(v);
        else if (key == "A_INPUT")
            at.a_input = src();
        else if (key == "B_INPUT")
            at.b_input = src();
        else if (key == "USE_DPORT")
            at.use_dport =
                one_of(key, v, std::map<std::string, bool>({{"FALSE", false}, {"TRUE", true}}));
        else if (key == "USE_MULT")
            at.use_mult =
                one_of(key, v,
                       std::map<std::string, mult_usage>({{"NONE", mult_usage::none},
                                                          {"MULTIPLY", mult_usage::multiply},
                                                          {"DYNAMIC", mult_usage::dynamic}}));
        else if (key == "USE_SIMD")
            at.use_simd = one_of(key, v,
                                 std::map<std::string, simd_mode>({{"ONE48", simd_mode::one48},
                                                                   {"TWO24", simd_mode::two24},
                                                                   {"FOUR12", simd_mode::four12}}));
        else if (key == "USE_PATTERN_DETECT")
            at.use_pattern_detect = one_of(
                key, v, std::map<std::string, bool>({{"NO_PATDET", false}, {"PATDET", true}}));
        else if (key == "PATTERN")
            at.pattern = hex48(v);
        else if (key == "MASK")
            at.mask = hex48(v);
        else if (key == "FROM") {
            from = -1;
            for (size_t i = 0; i < earlier.size(); ++i)
                if (earlier[i].name == v) from = static_cast<int>(i);
            if (from < 0) fail("FROM=" + v + " is not an earlier configuration");
        } else {
            fail(key + " is not a parameter the differential test takes");
        }
    }
    at.validate();
    return at;
}

std::vector<config> read_configs() {
    std::ifstream f(LNT_DSP48E1_CONFIGS);
    if (!f) throw std::runtime_error("cannot read " LNT_DSP48E1_CONFIGS);
    std::vector<config> out;
    std::string line;
    while (std::getline(f, line)) {
        line = line.substr(0, line.find('#'));
        std::istringstream words(line);
        config c;
        if (!(words >> c.name)) continue;
        std::vector<std::string> params;
        for (std::string w; words >> w;) params.push_back(w);
        c.attr = parse_attributes(c.name, params, c.from, out);
        out.push_back(c);
    }
    return out;
}

uint64_t env_or(const char* name, uint64_t def) {
    const char* v = std::getenv(name);
    return v && *v ? std::stoull(v) : def;
}

TEST(configs, parse_and_are_legal) {
    const auto configs = read_configs();
    ASSERT_GE(configs.size(), 20u);
    std::set<std::string> names;
    for (const config& c : configs) EXPECT_TRUE(names.insert(c.name).second) << c.name;
    // The cascade partners point back at their upstream slice.
    int cascades = 0;
    for (const config& c : configs) cascades += c.from >= 0;
    EXPECT_GE(cascades, 3);
}

#ifdef LNT_DSP48E1_ORACLE_MISSING

TEST(differential, operations) {
    GTEST_SKIP() << LNT_DSP48E1_ORACLE_MISSING;
}
TEST(differential, every_input_every_cycle) {
    GTEST_SKIP() << LNT_DSP48E1_ORACLE_MISSING;
}
TEST(differential, catches_a_wrong_model) {
    GTEST_SKIP() << LNT_DSP48E1_ORACLE_MISSING;
}

#else

// Random w-bit pattern biased to the edges that carry and overflow.
uint64_t edgy(std::mt19937_64& rng, unsigned w) {
    const uint64_t all = w >= 64 ? ~uint64_t{0} : (uint64_t{1} << w) - 1;
    const uint64_t top = uint64_t{1} << (w - 1);
    switch (rng() % 8) {
    case 0:
        return 0;
    case 1:
        return all;
    case 2:
        return top;
    case 3:
        return top - 1;
    case 4:
        return rng() & 0xF;
    case 5:
        return (all - (rng() & 0xF)) & all;
    default:
        return rng() & all;
    }
}

// The (OPMODE, ALUMODE, CARRYINSEL) choices the configuration allows in isolation, split so
// that multiplies (few of them) are drawn as often as everything else.
struct control_set {
    std::vector<uint16_t> multiply, other; // opmode | alumode << 7 | carryinsel << 11
};

control_set legal_controls(const d::attributes& at) {
    control_set set;
    const d::slice s(at);
    for (unsigned op = 0; op < 128; ++op)
        for (unsigned alu = 0; alu < 16; ++alu)
            for (unsigned cis = 0; cis < 8; ++cis) {
                d::inputs in;
                in.opmode = static_cast<uint8_t>(op);
                in.alumode = static_cast<uint8_t>(alu);
                in.carryinsel = static_cast<uint8_t>(cis);
                if (!s.check(in).empty()) continue;
                const uint16_t code = static_cast<uint16_t>(op | alu << 7 | cis << 11);
                ((op & 0xF) == 0x5 ? set.multiply : set.other).push_back(code);
            }
    return set;
}

struct port_snapshot {
    d::inputs in;
    d::clock_enables ce;
    d::resets rst;
};

uint16_t ce_bits(const d::clock_enables& ce) {
    const bool b[] = {ce.a1, ce.a2, ce.b1,     ce.b2,   ce.c,       ce.d,      ce.ad,
                      ce.m,  ce.p,  ce.inmode, ce.ctrl, ce.alumode, ce.carryin};
    uint16_t v = 0;
    for (unsigned i = 0; i < 13; ++i) v |= static_cast<uint16_t>(b[i] << i);
    return v;
}

uint16_t rst_bits(const d::resets& r) {
    const bool b[] = {r.a, r.b, r.c, r.d, r.m, r.p, r.inmode, r.ctrl, r.alumode, r.allcarryin};
    uint16_t v = 0;
    for (unsigned i = 0; i < 10; ++i) v |= static_cast<uint16_t>(b[i] << i);
    return v;
}

std::string describe(const port_snapshot& s) {
    std::ostringstream o;
    o << std::hex << "A=" << s.in.a << " B=" << s.in.b << " C=" << s.in.c << " D=" << s.in.d
      << " PCIN=" << s.in.pcin << " ACIN=" << s.in.acin << " BCIN=" << s.in.bcin
      << " OPMODE=" << int(s.in.opmode) << " ALUMODE=" << int(s.in.alumode)
      << " INMODE=" << int(s.in.inmode) << " CARRYINSEL=" << int(s.in.carryinsel)
      << " CARRYIN=" << s.in.carryin << " CARRYCASCIN=" << s.in.carrycascin
      << " CE=" << ce_bits(s.ce) << " RST=" << rst_bits(s.rst);
    return o.str();
}

enum class stimulus { operations, streams };

struct instance_stats {
    uint64_t vectors = 0, multsignout_compared = 0, carryout_compared = 0;
    uint64_t pd_true = 0, pd_false = 0, flow_true = 0, redrawn = 0, ops = 0;
};

// Every configuration's model next to its yosys instance, stepped together.
class bench {
  public:
    bench(std::vector<config> configs, uint64_t seed, stimulus kind)
        : configs_(std::move(configs)), kind_(kind), rng_(seed), stats_(configs_.size()),
          history_(configs_.size()), count_(configs_.size()) {
        ctx_ = std::make_unique<VerilatedContext>();
        ctx_->randReset(2); // yosys's X constants: random bits (registers still start at 0)
        ctx_->randSeed(static_cast<int>(seed & 0x7fffffff));
        top_ = std::make_unique<Vdsp48e1_oracle>(ctx_.get());
        if (std::size(top_->p) != configs_.size())
            throw std::runtime_error("the Verilated oracle has a different configuration count; "
                                     "rebuild after editing oracle_configs.txt");
        for (const config& c : configs_) {
            controls_.push_back(legal_controls(c.attr));
            slices_.emplace_back(c.attr);
            const bool piped = kind_ == stimulus::operations && c.from < 0;
            pipes_.push_back(piped ? std::optional<d::pipeline>(d::pipeline(c.attr))
                                   : std::nullopt);
            slices_.back().in.multsignin = true;
        }
        top_->clk = 0;
        top_->eval();
    }

    // Replaces instance `i`'s model (with the same legality) to show the comparison bites.
    void use_model(size_t i, const d::attributes& at) {
        slices_[i] = d::slice(at);
        slices_[i].in.multsignin = true;
        if (pipes_[i]) pipes_[i] = d::pipeline(at);
    }

    void run(uint64_t cycles) {
        for (uint64_t n = 0; n < cycles; ++n, ++cycle_) step();
    }

    const std::vector<std::string>& mismatches() const { return mismatches_; }
    uint64_t mismatch_count(size_t i) const { return count_[i]; }
    const instance_stats& stats(size_t i) const { return stats_[i]; }
    const std::vector<config>& configs() const { return configs_; }

  private:
    const d::slice& view(size_t i) const { return pipes_[i] ? pipes_[i]->core() : slices_[i]; }

    d::inputs random_inputs(size_t i, bool controls_too) {
        const config& c = configs_[i];
        d::inputs in;
        in.a = static_cast<uint32_t>(edgy(rng_, 30));
        in.b = static_cast<uint32_t>(edgy(rng_, 18));
        in.c = edgy(rng_, 48);
        if (c.attr.use_pattern_detect && rng_() % 4 == 0)
            in.c = (c.attr.pattern ^ (rng_() & c.attr.mask)) & d::mask48; // near the pattern
        in.d = static_cast<uint32_t>(edgy(rng_, 25));
        in.pcin = edgy(rng_, 48);
        in.acin = static_cast<uint32_t>(edgy(rng_, 30));
        in.bcin = static_cast<uint32_t>(edgy(rng_, 18));
        in.carryin = rng_() & 1;
        in.carrycascin = rng_() & 1;
        in.multsignin = true;
        if (controls_too) {
            const control_set& cs = controls_[i];
            const auto& pool = (!cs.multiply.empty() && (rng_() & 1)) ? cs.multiply : cs.other;
            const uint16_t code = pool[rng_() % pool.size()];
            in.opmode = code & 0x7F;
            in.alumode = (code >> 7) & 0xF;
            in.carryinsel = (code >> 11) & 0x7;
            in.inmode = static_cast<uint8_t>(rng_() & 0x1F);
            if (c.attr.areg == 0) in.inmode &= ~d::inmode::a1;
            if (c.attr.breg == 0) in.inmode &= ~d::inmode::b1;
            if (c.attr.use_pattern_detect && rng_() % 8 == 0) { // P = C, near the pattern
                in.opmode = d::opmode::z_c;
                in.alumode = d::alumode::add;
                in.carryinsel = d::carryinsel::carryin;
                in.carryin = false;
            }
        }
        return in;
    }

    void cascade_in(size_t i, d::inputs& in) const {
        if (configs_[i].from < 0) return;
        const d::outputs up = view(static_cast<size_t>(configs_[i].from)).out();
        in.acin = up.acout;
        in.bcin = up.bcout;
        in.pcin = up.p;
        in.carrycascin = up.carrycascout;
    }

    // A whole stream cycle: every port, enable and reset random, redrawn (at most 8 times, then
    // the all-zero controls) until neither this cycle nor what it leaves in the registers is
    // illegal.
    void drive_stream(size_t i) {
        d::slice& s = slices_[i];
        for (int attempt = 0;; ++attempt) {
            const bool fallback = attempt == 8;
            d::inputs in = random_inputs(i, !fallback);
            cascade_in(i, in);
            d::clock_enables ce;
            d::resets rst;
            if (!fallback) {
                for (bool* b : {&ce.a1, &ce.a2, &ce.b1, &ce.b2, &ce.c, &ce.d, &ce.ad, &ce.m, &ce.p,
                                &ce.inmode, &ce.ctrl, &ce.alumode, &ce.carryin})
                    *b = rng_() % 8 != 0;
                for (bool* b : {&rst.a, &rst.b, &rst.c, &rst.d, &rst.m, &rst.p, &rst.inmode,
                                &rst.ctrl, &rst.alumode, &rst.allcarryin})
                    *b = rng_() % 32 == 0;
            }
            d::slice trial = s;
            trial.in = in;
            trial.ce = ce;
            trial.rst = rst;
            try {
                trial.out();
                trial.clock();
                trial.in.opmode = trial.in.alumode = trial.in.carryinsel = trial.in.inmode = 0;
                trial.ce = {};
                trial.rst = {};
                trial.out();
                trial.clock();
            } catch (const d::illegal&) {
                if (fallback) throw;
                ++stats_[i].redrawn;
                continue;
            }
            s.in = in;
            s.ce = ce;
            s.rst = rst;
            return;
        }
    }

    // An operation (or, 1 in 8, none) through the pipeline, redrawn as above; a candidate is
    // tried on a copy flushed to its result.
    void drive_operation(size_t i) {
        d::pipeline& p = *pipes_[i];
        if (rng_() % 8 == 0) return;
        for (int attempt = 0; attempt < 8; ++attempt) {
            const d::inputs op = random_inputs(i, true);
            d::pipeline trial = p;
            try {
                trial.issue(op);
                while (trial.in_flight()) trial.clock();
            } catch (const d::illegal&) {
                ++stats_[i].redrawn;
                continue;
            } catch (const std::logic_error&) { // needs a port another operation holds
                ++stats_[i].redrawn;
                continue;
            }
            p.issue(op);
            ++stats_[i].ops;
            return;
        }
    }

    void to_oracle(size_t i) {
        const d::slice& s = view(i);
        const d::inputs& in = s.in;
        top_->a[i] = in.a;
        top_->b[i] = in.b;
        top_->c[i] = in.c;
        top_->d[i] = in.d;
        top_->pcin[i] = in.pcin;
        top_->acin[i] = in.acin;
        top_->bcin[i] = in.bcin;
        top_->carrycascin[i] = in.carrycascin;
        top_->multsignin[i] = in.multsignin;
        top_->opmode[i] = in.opmode;
        top_->alumode[i] = in.alumode;
        top_->inmode[i] = in.inmode;
        top_->carryinsel[i] = in.carryinsel;
        top_->carryin[i] = in.carryin;
        top_->ce[i] = ce_bits(s.ce);
        top_->rst[i] = rst_bits(s.rst);
        auto& h = history_[i];
        h.push_back({in, s.ce, s.rst});
        if (h.size() > 6) h.pop_front();
    }

    void compare(size_t i) {
        const config& c = configs_[i];
        const d::outputs m = view(i).out();
        instance_stats& st = stats_[i];
        ++st.vectors;
        const auto check = [&](const char* what, uint64_t model, uint64_t yosys) {
            if (model == yosys) return;
            ++count_[i];
            if (mismatches_.size() >= 12) return;
            std::ostringstream o;
            o << c.name << " cycle " << cycle_ << ": " << what << " model 0x" << std::hex << model
              << " yosys 0x" << yosys << std::dec << "\n  ports, oldest first:";
            for (const port_snapshot& s : history_[i]) o << "\n    " << describe(s);
            mismatches_.push_back(o.str());
        };
        check("P", m.p, top_->p[i]);
        check("PCOUT", m.p, top_->pcout[i]);
        check("ACOUT", m.acout, top_->acout[i]);
        check("BCOUT", m.bcout, top_->bcout[i]);
        check("CARRYOUT", m.carryout & m.carryout_valid, top_->carryout[i] & m.carryout_valid);
        st.carryout_compared += m.carryout_valid != 0;
        check("CARRYCASCOUT", m.carrycascout, top_->carrycascout[i]);
        if (m.multsignout_valid && !top_->macc_extend[i]) {
            check("MULTSIGNOUT", m.multsignout, top_->multsignout[i]);
            ++st.multsignout_compared;
        }
        check("PATTERNDETECT", m.patterndetect, top_->patterndetect[i]);
        check("PATTERNBDETECT", m.patternbdetect, top_->patternbdetect[i]);
        (m.patterndetect ? st.pd_true : st.pd_false)++;
        if (c.attr.preg) {
            check("OVERFLOW", m.overflow, top_->overflow[i]);
            check("UNDERFLOW", m.underflow, top_->underflow[i]);
            st.flow_true += m.overflow || m.underflow;
        }
    }

    void step() {
        const size_t n = configs_.size();
        for (size_t i = 0; i < n; ++i) { // upstream slices come first
            if (pipes_[i])
                drive_operation(i);
            else
                drive_stream(i);
            to_oracle(i);
        }
        top_->clk = 0;
        top_->eval();
        for (size_t i = 0; i < n; ++i) compare(i);
        top_->clk = 1;
        top_->eval();
        for (size_t i = 0; i < n; ++i) {
            if (pipes_[i])
                pipes_[i]->clock();
            else
                slices_[i].clock();
        }
    }

    std::vector<config> configs_;
    stimulus kind_;
    std::mt19937_64 rng_;
    std::unique_ptr<VerilatedContext> ctx_;
    std::unique_ptr<Vdsp48e1_oracle> top_;
    std::vector<control_set> controls_;
    std::vector<d::slice> slices_;
    std::vector<std::optional<d::pipeline>> pipes_;
    std::vector<instance_stats> stats_;
    std::vector<std::deque<port_snapshot>> history_;
    std::vector<uint64_t> count_;
    std::vector<std::string> mismatches_;
    uint64_t cycle_ = 0;
};

// Runs, reports per configuration, and checks that no comparison went unexercised.
void run_and_check(stimulus kind, uint64_t seed_offset) {
    const uint64_t cycles = env_or("LNT_DSP48E1_DIFF_CYCLES", 10000);
    const uint64_t seed = env_or("LNT_DSP48E1_DIFF_SEED", 1) + seed_offset;
    bench b(read_configs(), seed, kind);
    const auto t0 = std::chrono::steady_clock::now();
    b.run(cycles);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    uint64_t total = 0;
    std::ostringstream table;
    table << std::left << std::setw(18) << "configuration" << std::right << std::setw(10)
          << "vectors" << std::setw(10) << "ops" << std::setw(10) << "redrawn" << std::setw(10)
          << "msignout" << std::setw(10) << "carryout" << std::setw(10) << "pd=1" << std::setw(10)
          << "o/uflow"
          << "\n";
    for (size_t i = 0; i < b.configs().size(); ++i) {
        const config& c = b.configs()[i];
        const instance_stats& st = b.stats(i);
        total += st.vectors;
        table << std::left << std::setw(18) << c.name << std::right << std::setw(10) << st.vectors
              << std::setw(10) << st.ops << std::setw(10) << st.redrawn << std::setw(10)
              << st.multsignout_compared << std::setw(10) << st.carryout_compared << std::setw(10)
              << st.pd_true << std::setw(10) << st.flow_true << "\n";
        EXPECT_EQ(b.mismatch_count(i), 0u) << c.name;
        // Coverage: each comparison that can be made here was made often enough to bite.
        if (c.attr.multiplier()) {
            EXPECT_GT(st.multsignout_compared, st.vectors / 4) << c.name;
        } else {
            EXPECT_GT(st.carryout_compared, st.vectors / 4) << c.name;
        }
        if (c.attr.use_pattern_detect) {
            EXPECT_GT(st.pd_true, st.vectors / 100) << c.name;
            EXPECT_GT(st.pd_false, st.vectors / 100) << c.name;
            if (c.attr.preg) {
                EXPECT_GT(st.flow_true, 0u) << c.name;
            }
        }
        if (kind == stimulus::operations && c.from < 0) {
            EXPECT_GT(st.ops, st.vectors / 2) << c.name;
        }
    }
    std::cout << table.str() << total << " vectors, " << b.configs().size()
              << " configurations, seed " << seed << ", " << s << " s ("
              << static_cast<uint64_t>(total / s) << " vectors/s)\n";
    for (const std::string& m : b.mismatches()) ADD_FAILURE() << m;
}

TEST(differential, operations) {
    run_and_check(stimulus::operations, 0);
}

TEST(differential, every_input_every_cycle) {
    run_and_check(stimulus::streams, 1000);
}

// The comparison bites: a model built with one attribute different from its yosys instance (one
// that changes no legality, so the stimulus stays valid for both) disagrees, and only there.
TEST(differential, catches_a_wrong_model) {
    std::vector<config> configs = read_configs();
    std::map<std::string, d::attributes> wrong;
    for (const config& c : configs) {
        d::attributes at = c.attr;
        if (c.name == "mult")
            at.creg = 0; // C one edge early
        else if (c.name == "alu_two24")
            at.use_simd = d::simd_mode::one48;
        else if (c.name == "patdet_pattern")
            at.mask ^= 0xF0;
        else if (c.name == "mult_a2b2")
            at.areg = at.acascreg = 1;
        else if (c.name == "casc_hi")
            at.b_input = d::input_source::direct;
        else
            continue;
        wrong[c.name] = at;
    }
    ASSERT_EQ(wrong.size(), 5u);
    for (stimulus kind : {stimulus::operations, stimulus::streams}) {
        bench b(configs, 7, kind);
        for (size_t i = 0; i < configs.size(); ++i)
            if (auto w = wrong.find(configs[i].name); w != wrong.end()) b.use_model(i, w->second);
        b.run(2000);
        for (size_t i = 0; i < configs.size(); ++i) {
            const bool is_wrong = wrong.count(configs[i].name) != 0;
            // casc_hi's upstream is right, so only casc_hi itself may disagree.
            if (is_wrong) {
                EXPECT_GT(b.mismatch_count(i), 0u) << configs[i].name;
            } else {
                EXPECT_EQ(b.mismatch_count(i), 0u) << configs[i].name;
            }
        }
    }
}

#endif

} // namespace
