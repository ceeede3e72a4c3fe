// Helpers for the variants' stream tests: inputs and golden results, the stage-record rules a
// MicroBlaze processing system's firmware guarantees (V1, V2), and comparing two simulations,
// one in a forked child (SystemC elaborates once a process).
#pragma once

#include "config/params.hpp"
#include "lnt/fnv1a.hpp"
#include "lnt/golden.hpp"
#include "lnt/params.hpp"
#include "streams/streams.hpp"
#include "testbench/testbench.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace lnt::test {

using lnt::testbench::run_variant;
using lnt::testbench::variant_run;
using lnt::variants::stage_record;

// ---- inputs ---------------------------------------------------------------------------------

// Applies `sets` (as `--set` gives them) and reads the algorithm's parameters.
inline lnt_params params_with(config::registry& reg, const std::vector<std::string>& sets) {
    for (const std::string& s : sets) reg.set_override(s);
    return read_params(config::scope(reg, "lnt"));
}

inline std::vector<streams::frame> read_stream(const std::string& source, const lnt_params& p,
                                               int max_frames, bool resize = false) {
    streams::stream_options o;
    o.width = p.width;
    o.height = p.height;
    o.max_frames = max_frames;
    o.resize = resize;
    auto s = streams::open_stream(source, o);
    std::vector<streams::frame> frames;
    for (streams::frame f; s->next(f);) frames.push_back(std::move(f));
    return frames;
}

// The golden model on the same frames, with the same ROI verdicts.
inline std::vector<frame_result> golden_for(const lnt_params& p,
                                            const std::vector<streams::frame>& frames) {
    golden_model g(p);
    std::vector<frame_result> out;
    for (const streams::frame& f : frames) out.push_back(g.process(f.image, f.roi_valid));
    return out;
}

inline std::string join(const std::vector<std::string>& lines) {
    std::string s;
    for (const std::string& l : lines) s += "\n  " + l;
    return s;
}

// ---- what the firmware guarantees about its stage records -----------------------------------

using stage_key = std::tuple<int, std::string, std::string>; // frame, stage, unit

inline std::string unit_of(int u) {
    return "pu" + std::to_string(u);
}

// The processing system's units as the records name them (a MicroBlaze PU "pu1", a V3 element
// "cpe1"): the ROI unit is the one that ran S2, the scoring units those that ran S9, in name
// order (PU0 runs S1 and T_S and is "pu0" in every variant).
struct processing_units {
    std::string roi = "pu1";
    std::vector<std::string> scoring;
};
inline processing_units units_of(const variant_run& run) {
    processing_units u;
    std::set<std::string> scoring;
    for (const stage_record& r : run.stages) {
        if (r.stage == "S2") u.roi = r.unit;
        if (r.stage == "S9") scoring.insert(r.unit);
    }
    u.scoring.assign(scoring.begin(), scoring.end());
    return u;
}

// Every frame has S1 and S10 on PU0, S9 and S10 on every PS unit, S2..S8 on the ROI unit exactly
// when its ROI is valid, and nothing else; each record has start <= end; a unit's records never
// overlap; and the stages follow the data: S1 -> S2 .. S8 (ROI unit), S1 and S3 -> S9 (the ROI
// statistics), S9 -> S10 and S8 -> S10 (the LUT) on each PS unit, PS S10 -> PU0 S10 (T_S), and
// the camera's frame-ready -> S1, the mask in DDR = end of PU0's S10.
inline void check_stage_records(const variant_run& run, const std::vector<streams::frame>& frames,
                                int ps_units) {
    std::map<stage_key, stage_record> by_key;
    std::map<std::string, std::vector<stage_record>> by_unit;
    for (const stage_record& r : run.stages) {
        EXPECT_LE(r.start_cycle, r.end_cycle)
            << r.stage << " of frame " << r.frame << " on " << r.unit;
        EXPECT_TRUE(by_key.emplace(stage_key{r.frame, r.stage, r.unit}, r).second)
            << "two " << r.stage << " records for frame " << r.frame << " on " << r.unit;
        by_unit[r.unit].push_back(r);
    }
    for (auto& [unit, records] : by_unit) {
        std::sort(records.begin(), records.end(), [](const stage_record& a, const stage_record& b) {
            return a.start_cycle < b.start_cycle;
        });
        for (std::size_t i = 1; i < records.size(); ++i)
            EXPECT_LE(records[i - 1].end_cycle, records[i].start_cycle)
                << unit << ": " << records[i - 1].stage << " f" << records[i - 1].frame
                << " overlaps " << records[i].stage << " f" << records[i].frame;
    }

    const processing_units units = units_of(run);
    EXPECT_EQ(int(units.scoring.size()), ps_units) << "units that ran S9";
    std::size_t expected = 0;
    for (const streams::frame& f : frames) {
        const int n = f.index;
        auto get = [&](const char* stage, const std::string& unit) -> const stage_record* {
            auto it = by_key.find({n, stage, unit});
            return it == by_key.end() ? nullptr : &it->second;
        };
        const stage_record* s1 = get("S1", "pu0");
        const stage_record* ts = get("S10", "pu0");
        ASSERT_TRUE(s1 && ts) << "frame " << n << " lacks S1 or S10 on pu0";
        expected += 2;
        const auto t = run.timing.find(n);
        ASSERT_NE(t, run.timing.end()) << "no timing for frame " << n;
        EXPECT_LE(t->second.written_cycle, s1->start_cycle) << "frame " << n;
        EXPECT_EQ(t->second.mask_cycle, ts->end_cycle) << "frame " << n;
        EXPECT_GE(t->second.mask_cycle, t->second.written_cycle) << "frame " << n;
        EXPECT_EQ(t->second.roi_valid, f.roi_valid) << "frame " << n;

        static const char* pu1_stages[] = {"S2", "S3", "S4", "S5", "S6", "S7", "S8"};
        const stage_record* prev = s1;
        for (const char* st : pu1_stages) {
            const stage_record* r = get(st, units.roi);
            if (!f.roi_valid) {
                EXPECT_EQ(r, nullptr) << st << " ran for ROI-invalid frame " << n;
                continue;
            }
            ASSERT_NE(r, nullptr) << "frame " << n << " lacks " << st << " on " << units.roi;
            ++expected;
            EXPECT_LE(prev->end_cycle, r->start_cycle)
                << "frame " << n << ": " << st << " starts before " << prev->stage << " ends";
            prev = r;
        }
        const stage_record* s3 = f.roi_valid ? get("S3", units.roi) : nullptr;
        const stage_record* s8 = f.roi_valid ? get("S8", units.roi) : nullptr;
        for (const std::string& u : units.scoring) {
            const stage_record* s9 = get("S9", u);
            const stage_record* s10 = get("S10", u);
            ASSERT_TRUE(s9 && s10) << "frame " << n << " lacks S9 or S10 on " << u;
            expected += 2;
            EXPECT_LE(s1->end_cycle, s9->start_cycle) << "frame " << n << " S9 on " << u;
            if (s3) {
                EXPECT_LE(s3->end_cycle, s9->start_cycle) << "frame " << n << " S9 on " << u;
            }
            EXPECT_LE(s9->end_cycle, s10->start_cycle) << "frame " << n << " on " << u;
            if (s8) {
                EXPECT_LE(s8->end_cycle, s10->start_cycle) << "frame " << n << " on " << u;
            }
            EXPECT_LE(s10->end_cycle, ts->end_cycle) << "frame " << n << ": T_S before " << u;
        }
    }
    EXPECT_EQ(run.stages.size(), expected) << "records beyond S1..S10 of the stream's frames";
}

// ---- comparing two simulations: one in a forked child ---------------------------------------

// A compact, exact text of a run: stage records, per-frame timing, masks and LUTs (hashed),
// mismatches. Two runs are identical exactly when their summaries are.
inline std::string summarize(const variant_run& r) {
    std::ostringstream o;
    for (const std::string& m : r.mismatches) o << "mismatch " << m << "\n";
    for (const stage_record& s : r.stages)
        o << "stage " << s.frame << ' ' << s.stage << ' ' << s.unit << ' ' << s.start_cycle << ' '
          << s.end_cycle << "\n";
    for (const auto& [n, t] : r.timing)
        o << "timing " << n << ' ' << t.written_cycle << ' ' << t.mask_cycle << ' ' << t.hist_depth
          << ' ' << t.kmeans_iters << ' ' << t.horizon << "\n";
    for (const testbench::variant_frame& f : r.frames) {
        uint64_t h = fnv1a(f.mask.px.data(), f.mask.px.size());
        for (const learned_model& l : f.lut) {
            h = fnv1a(&l.used, sizeof l.used, h);
            h = fnv1a(l.mu.data(), sizeof l.mu, h);
            h = fnv1a(l.cms.e.data(), sizeof l.cms.e, h);
            h = fnv1a(&l.w, sizeof l.w, h);
            h = fnv1a(l.acms.e.data(), sizeof l.acms.e, h);
            h = fnv1a(&l.dcms, sizeof l.dcms, h);
        }
        o << "frame " << f.frame << ' ' << f.horizon << ' ' << std::hex << h << std::dec << "\n";
    }
    o << "end " << r.end_cycle << "\n";
    return o.str();
}

// summarize() and every component's statistics, one line each.
inline std::string summarize_with_components(const variant_run& r) {
    std::string s = summarize(r);
    for (const models::stat_row& row : r.components)
        s += "component " + row.component + " " + row.stat + " " + std::to_string(row.value) + "\n";
    return s;
}

// Runs `body` in a forked child (a fresh SystemC kernel) while the caller goes on; result()
// returns what the body returned, or fails the test if the child threw or died. Fork happens
// before the parent creates any SystemC object.
class child_run {
  public:
    explicit child_run(const std::function<std::string()>& body) {
        char tmpl[] = "/tmp/lnt_variant_child_XXXXXX";
        const int fd = mkstemp(tmpl);
        if (fd < 0) throw std::runtime_error("mkstemp failed");
        close(fd);
        path_ = tmpl;
        std::fflush(nullptr); // the child must not repeat the parent's buffered output
        pid_ = fork();
        if (pid_ < 0) throw std::runtime_error("fork failed");
        if (pid_ == 0) {
            int code = 0;
            std::string out;
            try {
                out = body();
            } catch (const std::exception& e) {
                out = std::string("error: ") + e.what();
                code = 2;
            }
            std::ofstream(path_) << out;
            _exit(code);
        }
    }
    ~child_run() {
        if (pid_ > 0 && !waited_) waitpid(pid_, nullptr, 0);
        std::remove(path_.c_str());
    }
    child_run(const child_run&) = delete;
    child_run& operator=(const child_run&) = delete;

    // Waits for the child; `ok` is false (and the text says why) if it failed.
    std::string result(bool& ok) {
        int status = 0;
        waitpid(pid_, &status, 0);
        waited_ = true;
        std::ifstream in(path_);
        std::stringstream text;
        text << in.rdbuf();
        ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok && text.str().empty()) return "the child died, status " + std::to_string(status);
        return text.str();
    }

  private:
    pid_t pid_ = -1;
    bool waited_ = false;
    std::string path_;
};

// Stage cycles (end - start) by (frame, stage, unit), from a summary.
inline std::map<stage_key, uint64_t> stage_cycles(const std::string& summary) {
    std::map<stage_key, uint64_t> out;
    std::istringstream in(summary);
    for (std::string line; std::getline(in, line);) {
        std::istringstream l(line);
        std::string what, stage, unit;
        int frame = 0;
        uint64_t start = 0, end = 0;
        if (l >> what && what == "stage" && l >> frame >> stage >> unit >> start >> end)
            out[{frame, stage, unit}] = end - start;
    }
    return out;
}

inline std::vector<std::string> summary_mismatches(const std::string& summary) {
    std::vector<std::string> out;
    std::istringstream in(summary);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("mismatch ", 0) == 0) out.push_back(line);
    return out;
}

// The default stream for tests that compare two runs.
struct stream_input {
    lnt_params p;
    std::vector<streams::frame> frames;
    std::vector<frame_result> golden;
};
inline stream_input synthetic_input(int frames) {
    config::registry reg;
    stream_input in;
    in.p = params_with(reg, {});
    in.frames = read_stream("synthetic", in.p, frames);
    in.golden = golden_for(in.p, in.frames);
    return in;
}

inline std::string run_summary(const stream_input& in, const std::vector<std::string>& sets,
                               const std::string& variant = "v1") {
    config::registry reg;
    const lnt_params p = params_with(reg, sets);
    return summarize(run_variant(variant, reg, p, in.frames));
}

} // namespace lnt::test
