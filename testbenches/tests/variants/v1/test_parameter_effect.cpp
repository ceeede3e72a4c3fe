// Parameters that do nothing (issue 7, section 8): every parameter V1 declares (with the
// algorithm's and the simulator's, as `lnt-sim params --variant v1` lists them) is doubled one
// at a time on a 2-frame run of the default synthetic stream, and the run is compared with the
// run without any --set on its stage records, per-frame timing, end cycle, masks and LUTs and
// every component statistic (components.csv). A parameter "changes nothing" when all of them
// are identical. Such a parameter must be listed in `no_effect` with its reason, and a listed
// one that changes something fails too, so the list cannot go stale. Where a reason can be
// checked it is: from the baseline's statistics, or by a run under the condition where the
// parameter must act. A doubled value that is refused counts as an effect when the refusal is a
// config::error naming the parameter (the intended check) or is listed in `expected_refusals`;
// any other failure fails the test.
//
// The algorithm's parameters are compared with the baseline too, not with golden: the testbench
// checks each run against golden computed with the same parameters (and any mismatch fails).
//
// SystemC elaborates once per process: the parameter list and every run come from forked
// children (a fresh kernel each), two at a time; the parent never creates a SystemC object.
#include "config/params.hpp"
#include "lnt/fnv1a.hpp"
#include "lnt/golden.hpp"
#include "lnt/params.hpp"
#include "models/microblaze/loop_costs.hpp"
#include "streams/streams.hpp"
#include "testbench/testbench.hpp"

#include <gtest/gtest.h>

#include <fnmatch.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace lnt;

namespace {

// ---- one run, as text to compare -------------------------------------------------------------

// One line per fact, its first word the section. Sections of a run that was refused or failed:
// config_error, error, timeout.
using sections = std::map<std::string, std::vector<std::string>>;

sections split(const std::string& text) {
    sections out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        out[line.substr(0, line.find(' '))].push_back(line);
    return out;
}

const std::vector<std::string>& lines(const sections& s, const std::string& name) {
    static const std::vector<std::string> none;
    const auto it = s.find(name);
    return it == s.end() ? none : it->second;
}

bool ok(const sections& s) {
    return s.count("config_error") + s.count("error") + s.count("timeout") == 0;
}

// Which sections differ, each with its first differing line: empty when the runs are identical.
std::string differences(const sections& base, const sections& run) {
    sections names = base;
    for (const auto& [name, l] : run) names[name];
    std::string d;
    for (const auto& [name, ignored] : names) {
        const auto& b = lines(base, name);
        const auto& r = lines(run, name);
        if (b == r) continue;
        std::size_t i = 0;
        while (i < b.size() && i < r.size() && b[i] == r[i]) ++i;
        d += "\n      " + name + ": '" + (i < b.size() ? b[i] : "-") + "' -> '" +
             (i < r.size() ? r[i] : "-") + "'";
    }
    return d;
}

// The statistic `component` `name` of a run, or -1 when it has none.
int64_t stat(const sections& run, const std::string& component, const std::string& name) {
    const std::string prefix = "stat " + component + ' ' + name + ' ';
    for (const std::string& l : lines(run, "stat"))
        if (l.rfind(prefix, 0) == 0) return std::stoll(l.substr(prefix.size()));
    return -1;
}

// The number after `word` on each line of `section`.
std::vector<int64_t> fields(const sections& run, const std::string& section,
                            const std::string& word) {
    std::vector<int64_t> out;
    for (const std::string& l : lines(run, section)) {
        std::istringstream in(l);
        for (std::string w; in >> w;)
            if (w == word && in >> w) out.push_back(std::stoll(w));
    }
    return out;
}

std::string triple(const rgb3& v) {
    return std::to_string(v[0]) + "," + std::to_string(v[1]) + "," + std::to_string(v[2]);
}

// Sections stage, timing, mask, lut, end and stat; mismatch (against golden with the same
// parameters) and dropped (frames the camera dropped) when there are any.
std::string describe(const testbench::variant_run& r) {
    std::ostringstream o;
    for (const std::string& m : r.mismatches) o << "mismatch " << m << "\n";
    for (int d : r.dropped) o << "dropped " << d << "\n";
    for (const variants::stage_record& s : r.stages)
        o << "stage " << s.frame << ' ' << s.stage << ' ' << s.unit << ' ' << s.start_cycle << ' '
          << s.end_cycle << "\n";
    for (const auto& [n, t] : r.timing)
        o << "timing " << n << " written " << t.written_cycle << " mask " << t.mask_cycle
          << " depth " << t.hist_depth << " iters " << t.kmeans_iters << " horizon " << t.horizon
          << " roi " << t.roi_valid << ' ' << triple(t.roi_mean) << ' ' << triple(t.roi_var)
          << " lut " << t.lut.updates << ',' << t.lut.additions << ',' << t.lut.replacements << ','
          << t.lut.discards << " halvings " << t.lut.halvings << "\n";
    for (const testbench::variant_frame& f : r.frames) {
        std::size_t navigable = 0;
        for (uint8_t px : f.mask.px) navigable += px != 0;
        o << "mask " << f.frame << ' ' << f.mask.width << 'x' << f.mask.height << " navigable "
          << navigable << " hash " << std::hex << fnv1a(f.mask.px.data(), f.mask.px.size())
          << std::dec << " horizon " << f.horizon << "\n";
        for (std::size_t s = 0; s < f.lut.size(); ++s) {
            const learned_model& l = f.lut[s];
            o << "lut " << f.frame << ' ' << s << ' ' << l.used << ' ' << triple(l.mu) << " w "
              << l.w << " cms";
            for (int64_t e : l.cms.e) o << ' ' << e;
            o << " acms";
            for (int64_t e : l.acms.e) o << ' ' << e;
            o << " dcms " << to_decimal(l.dcms) << "\n";
        }
    }
    o << "end " << r.end_cycle << "\n";
    for (const models::stat_row& s : r.components)
        o << "stat " << s.component << ' ' << s.stat << ' ' << s.value << "\n";
    return o.str();
}

// A 2-frame V1 run with `sets`: its facts, or "config_error MESSAGE" when the configuration is
// refused; anything else thrown becomes "error MESSAGE" (run_children).
std::string run_with(const std::vector<std::string>& sets,
                     const std::vector<streams::frame>& default_frames) {
    config::registry reg;
    try {
        bool algorithm = false; // lnt.width and lnt.height change the frames
        for (const std::string& s : sets) {
            reg.set_override(s);
            algorithm = algorithm || s.rfind("lnt.", 0) == 0;
        }
        const lnt_params p = read_params(config::scope(reg, "lnt"));
        std::vector<streams::frame> frames;
        if (algorithm) {
            streams::stream_options so;
            so.width = p.width;
            so.height = p.height;
            so.max_frames = 2;
            auto s = streams::open_stream("synthetic", so);
            for (streams::frame f; s->next(f);) frames.push_back(std::move(f));
        }
        return describe(testbench::run_variant("v1", reg, p, algorithm ? frames : default_frames));
    } catch (const config::error& e) {
        return std::string("config_error ") + e.what();
    }
}

// ---- children ----------------------------------------------------------------------------------

struct job {
    std::function<std::string()> body;
    unsigned timeout_s;
};

// Runs each job's body in a forked child, at most `parallel` at a time; returns each one's text
// ("error MESSAGE" if it threw, "timeout N s" if SIGALRM stopped it) and its wall seconds.
std::vector<std::pair<std::string, double>> run_children(const std::vector<job>& jobs,
                                                         unsigned parallel) {
    using clock = std::chrono::steady_clock;
    struct child {
        std::size_t job;
        std::string file;
        clock::time_point start;
    };
    std::vector<std::pair<std::string, double>> out(jobs.size());
    std::map<pid_t, child> running;
    auto reap = [&] {
        int status = 0;
        const pid_t pid = waitpid(-1, &status, 0);
        const auto it = running.find(pid);
        if (it == running.end()) throw std::runtime_error("waitpid: not a child of this test");
        const child& c = it->second;
        std::ifstream in(c.file);
        std::stringstream text;
        text << in.rdbuf();
        std::remove(c.file.c_str());
        auto& [result, wall] = out[c.job];
        wall = std::chrono::duration<double>(clock::now() - c.start).count();
        if (WIFSIGNALED(status) && WTERMSIG(status) == SIGALRM)
            result = "timeout " + std::to_string(jobs[c.job].timeout_s) + " s";
        else if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
            result = text.str();
        else
            result = "error the child died, status " + std::to_string(status);
        running.erase(it);
    };
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        while (running.size() >= parallel) reap();
        char tmpl[] = "/tmp/lnt_v1_parameters_XXXXXX";
        const int fd = mkstemp(tmpl);
        if (fd < 0) throw std::runtime_error("mkstemp failed");
        close(fd);
        std::fflush(nullptr); // the child must not repeat the parent's buffered output
        const pid_t pid = fork();
        if (pid < 0) throw std::runtime_error("fork failed");
        if (pid == 0) {
            alarm(jobs[i].timeout_s);
            std::string text;
            try {
                text = jobs[i].body();
            } catch (const std::exception& e) {
                text = std::string("error ") + e.what();
            }
            std::ofstream(tmpl) << text;
            _exit(0);
        }
        running[pid] = {i, tmpl, clock::now()};
    }
    while (!running.empty()) reap();
    return out;
}

// ---- the declared parameters and their doubled values ----------------------------------------

struct declared {
    std::string key, type, value, range;
    // The key without its last name: the component ("v1.pu0" for "v1.pu0.use_div").
    std::string scope() const { return key.substr(0, key.rfind('.')); }
};

std::string declared_parameters() {
    config::registry reg;
    const lnt_params p = read_params(config::scope(reg, "lnt"));
    testbench::declare_parameters("v1", reg, p);
    std::string s;
    for (const config::param_info& d : reg.declared())
        s += d.key + "\t" + d.type + "\t" + d.value_text + "\t" + d.range_text + "\n";
    return s;
}

std::string format_real(double v) {
    std::ostringstream os;
    os.precision(12);
    os << v;
    return os.str();
}

// The range's ends as text (ints and reals).
std::pair<std::string, std::string> range_ends(const declared& d) {
    const auto comma = d.range.find(", ");
    if (d.range.size() < 5 || d.range.front() != '[' || d.range.back() != ']' ||
        comma == std::string::npos)
        throw std::runtime_error(d.key + ": unreadable range '" + d.range + "'");
    return {d.range.substr(1, comma - 1), d.range.substr(comma + 2, d.range.size() - comma - 3)};
}

// Twice the value in force, inside the declared range: a value already at the top takes the
// range's other end, 0 takes 1 (or the range's minimum). Bools flip, strings take another
// allowed value. Throws when there is none.
std::string doubled(const declared& d) {
    if (d.type == "bool") return d.value == "true" ? "false" : "true";
    if (d.type == "string") {
        std::istringstream alternatives(d.range);
        for (std::string a; std::getline(alternatives, a, '|');)
            if (a != d.value) return a;
        throw std::runtime_error(d.key + ": no other allowed value in '" + d.range + "'");
    }
    if (d.type != "int" && d.type != "real")
        throw std::runtime_error(d.key + ": unknown type '" + d.type + "'");
    const auto [lo_text, hi_text] = range_ends(d);
    const double lo = std::stod(lo_text), hi = std::stod(hi_text), v = std::stod(d.value);
    double x = std::min(std::max(v == 0 ? std::max(1.0, lo) : 2 * v, lo), hi);
    if (x == v) x = v == hi ? lo : hi;
    if (x == v) throw std::runtime_error(d.key + ": its range holds one value");
    // Integers up to 2^33 are exact in a double.
    return d.type == "int" ? std::to_string(int64_t(x)) : format_real(x);
}

// Whether `message` names `key` (not merely a longer key starting with it).
bool names_key(const std::string& message, const std::string& key) {
    for (auto at = message.find(key); at != std::string::npos; at = message.find(key, at + 1)) {
        const auto end = at + key.size();
        const char next = end < message.size() ? message[end] : ' ';
        if (!(std::isalnum(static_cast<unsigned char>(next)) || next == '_' || next == '.'))
            return true;
    }
    return false;
}

// ---- what may change nothing, and why --------------------------------------------------------

// A claim about the baseline run that makes a reason true: "" when it holds, else what does not.
using claim = std::function<std::string(const sections& base, const declared& d)>;

claim no_divide() {
    return [](const sections& base, const declared& d) -> std::string {
        const int64_t n = stat(base, d.scope(), "instr.div");
        return n == 0 ? "" : d.scope() + " instr.div = " + std::to_string(n);
    };
}

// The divider option set's table (a PU with use_div) charges every loop but PU1's (S2-S8) as the
// firmware set's: S1 on PU0, S9 and S10 on the PS PUs, and the firmware's own loops.
claim same_loops_with_divider() {
    return [](const sections&, const declared& d) -> std::string {
        const auto& firmware = models::loop_costs("firmware");
        const auto& divider = models::loop_costs("divider");
        for (std::size_t i = 0; i < firmware.size(); ++i) {
            if (firmware[i].stage >= 2 && firmware[i].stage <= 8) continue; // PU1's stages
            if (firmware[i].mix.n != divider[i].mix.n ||
                firmware[i].per_report.n != divider[i].per_report.n)
                return d.scope() + ": the divider set charges " + firmware[i].name + " otherwise";
        }
        return "";
    };
}

// The mailbox's FIFOs never held `depth` words, in either direction.
claim fifo_never_full() {
    return [](const sections& base, const declared& d) -> std::string {
        for (const char* dir : {"s0_to_s1.max_level", "s1_to_s0.max_level"}) {
            const int64_t level = stat(base, d.scope(), dir);
            if (level < 0 || level >= std::stoll(d.value))
                return d.scope() + " " + dir + " = " + std::to_string(level);
        }
        return "";
    };
}

claim camera_never_stalled() {
    return [](const sections& base, const declared&) -> std::string {
        const int64_t frames = stat(base, "v1.camera", "stalled_frames");
        const int64_t cycles = stat(base, "v1.camera", "stall_cycles");
        return frames == 0 && cycles == 0 ? ""
                                          : "v1.camera stalled_frames = " + std::to_string(frames) +
                                                ", stall_cycles = " + std::to_string(cycles);
    };
}

claim below_cap(const char* section, const char* word, const char* also_zero) {
    return [=](const sections& base, const declared& d) -> std::string {
        const auto values = fields(base, section, word);
        if (values.empty()) return std::string("no ") + word + " in the baseline";
        const int64_t most = *std::max_element(values.begin(), values.end());
        if (most >= std::stoll(d.value))
            return std::string(word) + " reaches " + std::to_string(most) + ", the cap is " +
                   d.value;
        for (int64_t z : also_zero ? fields(base, "timing", also_zero) : std::vector<int64_t>{})
            if (z != 0) return std::string(also_zero) + " = " + std::to_string(z);
        return "";
    };
}

struct listed {
    const char* pattern; // fnmatch over keys; every key it matches must change nothing
    const char* reason;
    claim holds = nullptr; // checked on the baseline
    // Set with the doubled value, this ("{scope}" = the parameter's component) makes it act:
    // the run with both must differ from the run with this alone.
    const char* acts_under = nullptr;
    // The range's minimum must be refused by a config::error naming the key (a capacity).
    bool smallest_refused = false;
};

const std::vector<listed> no_effect = {
    {"sim.quantum_ns",
     "timing is quantum-independent by design: every PU syncs before each wait and bus access "
     "and resumes at the event's own time (test v1.quantum_changes_cycles_by_less_than_a_bound)"},
    {"sim.fused_loops",
     "V1's PUs have no co-processor loops to fuse; where V2 and V3 fuse them the results are the "
     "same either way (test every_variant fused_variant.fused_loops_change_no_cycle_or_count)"},
    {"lnt.kmeans_max_iters", "K-means converges before the cap on both frames",
     below_cap("timing", "iters", nullptr)},
    {"lnt.w_cap", "no learned model's weight reaches the cap within 2 frames (no halving)",
     below_cap("lut", "w", "halvings")},
    // Not the PUs' local memories: their free bytes are reported (lmb.free_bytes).
    {"v1.ddr.size_bytes",
     "a capacity: a larger memory holds the same data at the same latency; too small is refused",
     nullptr, nullptr, true},
    {"v1.?[ab].size_bytes",
     "a capacity: a larger memory holds the same data at the same latency; too small is refused",
     nullptr, nullptr, true},
    {"v1.m.size_bytes",
     "a capacity: a larger memory holds the same data at the same latency; too small is refused",
     nullptr, nullptr, true},
    {"v1.pu?_m[ab].size_bytes",
     "a capacity: a larger memory holds the same data at the same latency; too small is refused",
     nullptr, nullptr, true},
    {"v1.pu?_k.size_bytes",
     "a capacity: a larger memory holds the same data at the same latency; too small is refused",
     nullptr, nullptr, true},
    {"v1.ddr.row_bytes", "acts only with v1.ddr.row_model = true (default false)", nullptr,
     "{scope}.row_model=true"},
    {"v1.ddr.banks", "acts only with v1.ddr.row_model = true (default false)", nullptr,
     "{scope}.row_model=true"},
    {"v1.ddr.row_miss_cycles", "acts only with v1.ddr.row_model = true (default false)", nullptr,
     "{scope}.row_model=true"},
    {"v1.camera.buffers", "no frame waits for a buffer in 2 frames: the ring of 3 never fills",
     camera_never_stalled()},
    {"v1.camera.policy", "no frame is due while its buffer is held in 2 frames (nothing to drop)",
     camera_never_stalled()},
    // use_div selects the divider option set's measured table (loop_costs.hpp): PU1's S4 changes
    // (test v1_pu_option_sets); PU0's and the PS PUs' loops compile alike with the divider.
    {"v1.pu[023].use_div", "the divider set's table charges this PU's loops as the firmware set's",
     same_loops_with_divider()},
    // Without the divider the calibrated code divides only through libgcc calls (loop-costs.csv:
    // no idiv in the firmware set), so no instruction costs soft_div_cycles.
    {"v1.pu*.soft_div_cycles", "the calibrated code divides only through libgcc calls",
     no_divide()},
    {"v1.pu*.soft_mul_cycles", "acts only without the hardware multiplier (use_hw_mul = true)",
     nullptr, "{scope}.use_hw_mul=false"},
    {"v1.pu*.soft_shift_amount", "acts only without the barrel shifter (use_barrel = true)",
     nullptr, "{scope}.use_barrel=false"},
    {"v1.pu*_intc.kind_of_intr",
     "edge and level latch alike: every source holds its line from the event until the handler "
     "clears it at the source, before acknowledging",
     nullptr, "{scope}.kind_of_edge=0"},
    {"v1.pu*_intc.kind_of_edge", "acts only on edge inputs (kind_of_intr = 0: all level)", nullptr,
     "{scope}.kind_of_intr=4294967295"},
    {"v1.mb_pu0_pu[123].depth", "the FIFO never fills in either direction", fifo_never_full()},
    {"v1.mb_pu1_pu3.depth", "the FIFO never fills in either direction", fifo_never_full()},
    {"v1.mb_pu2_pu3.depth", "the FIFO never fills in either direction", fifo_never_full()},
    {"v1.da.a.word_bytes", "its unit reaches it through byte views only: a 1-byte port costs the "
                           "same"},
    {"v1.db.a.word_bytes", "its unit reaches it through byte views only: a 1-byte port costs the "
                           "same"},
    {"v1.m.a.word_bytes", "its unit reaches it through byte views only: a 1-byte port costs the "
                          "same"},
    {"v1.pu[23]_m[ab].a.word_bytes", "its unit reaches it through byte views only: a 1-byte port "
                                     "costs the same"},
};

// Doubled values that are refused by a check whose message does not name the parameter, or
// that fail in another way; every other refusal must be a config::error naming the parameter.
struct refusal {
    const char* pattern;
    const char* outcome; // the run's first line starts with this
    const char* reason;
};
const std::vector<refusal> expected_refusals = {
    {"lnt.width", "config_error v1: a frame does not fit its 1 MB buffer of the memory map",
     "1280 x 960 RGB frames exceed the memory map's 1 MB frame buffers"},
    {"lnt.height", "config_error v1: a frame does not fit its 1 MB buffer of the memory map",
     "1280 x 960 RGB frames exceed the memory map's 1 MB frame buffers"},
    {"lnt.roi.row*", "config_error ROI ",
     "the doubled ROI lies outside the 320 x 240 decimated frame"},
    {"lnt.roi.cols_log2", "config_error ROI ",
     "the doubled ROI lies outside the 320 x 240 decimated frame"},
    {"v1.pu*_intc.kind_of_lvl", "timeout",
     "0 makes every level input active-low: idle lines read as raised and the interrupt never "
     "stops (the run never ends)"},
};
// Wall seconds allowed to a run expected not to end (a normal 2-frame run takes under 1 s).
constexpr unsigned never_ends_s = 3;

bool matches(const char* pattern, const std::string& key) {
    return fnmatch(pattern, key.c_str(), 0) == 0;
}

template <class T>
const T* first_match(const std::vector<T>& list, const std::string& key) {
    for (const T& e : list)
        if (matches(e.pattern, key)) return &e;
    return nullptr;
}

std::string expand(std::string text, const declared& d) {
    const std::string marker = "{scope}";
    for (auto at = text.find(marker); at != std::string::npos; at = text.find(marker))
        text.replace(at, marker.size(), d.scope());
    return text;
}

std::string first_line(const std::string& text) {
    return text.substr(0, text.find('\n'));
}

} // namespace

TEST(v1_parameters, every_parameter_changes_the_run_or_is_listed) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<streams::frame> frames;
    {
        config::registry reg;
        const lnt_params p = read_params(config::scope(reg, "lnt"));
        streams::stream_options so;
        so.width = p.width;
        so.height = p.height;
        so.max_frames = 2;
        auto stream = streams::open_stream("synthetic", so);
        for (streams::frame f; stream->next(f);) frames.push_back(std::move(f));
    }
    ASSERT_EQ(frames.size(), 2u);

    const std::string list = run_children({{declared_parameters, 60}}, 1).front().first;
    std::vector<declared> params;
    std::istringstream in(list);
    for (std::string line; std::getline(in, line);) {
        std::istringstream l(line);
        declared d;
        std::getline(l, d.key, '\t');
        std::getline(l, d.type, '\t');
        std::getline(l, d.value, '\t');
        std::getline(l, d.range, '\t');
        params.push_back(d);
    }
    ASSERT_GT(params.size(), 100u) << "the parameter list: " << list;

    // All runs in one batch: two baselines (a comparison means something only if a run is
    // reproducible), each parameter doubled, and the runs that check the listed reasons.
    std::vector<job> jobs;
    std::map<std::string, std::size_t> job_of; // sets, joined -> job index
    auto add = [&](const std::vector<std::string>& sets, unsigned timeout_s = 60) {
        std::string name;
        for (const std::string& s : sets) name += " " + s;
        const auto it = job_of.find(name);
        if (it != job_of.end()) return it->second;
        jobs.push_back({[&frames, sets] { return run_with(sets, frames); }, timeout_s});
        return job_of[name] = jobs.size() - 1;
    };
    jobs.push_back({[&frames] { return run_with({}, frames); }, 60});
    add({});
    struct item {
        declared d;
        std::string set;
        std::size_t run;
        const listed* l;
        const refusal* r;
        std::size_t condition = 0, under = 0, smallest = 0;
    };
    std::vector<item> items;
    for (const declared& d : params) {
        item it{d, "", 0, first_match(no_effect, d.key), first_match(expected_refusals, d.key)};
        try {
            it.set = d.key + "=" + doubled(d);
        } catch (const std::exception& e) {
            ADD_FAILURE() << e.what();
            continue;
        }
        const bool never_ends = it.r && std::string(it.r->outcome) == "timeout";
        it.run = add({it.set}, never_ends ? never_ends_s : 60);
        if (it.l && it.l->acts_under) {
            it.condition = add({expand(it.l->acts_under, d)});
            it.under = add({expand(it.l->acts_under, d), it.set});
        }
        if (it.l && it.l->smallest_refused) it.smallest = add({d.key + "=" + range_ends(d).first});
        items.push_back(it);
    }
    const auto out = run_children(jobs, 2);
    ASSERT_EQ(out[0].first, out[1].first) << "two runs without --set differ";
    const sections base = split(out[0].first);
    ASSERT_TRUE(ok(base)) << first_line(out[0].first);
    ASSERT_EQ(base.count("mismatch"), 0u) << out[0].first;

    std::ostringstream refused, none, changed;
    std::size_t with_effect = 0, without = 0;
    std::map<const void*, int> used; // list entries that matched a parameter
    for (const item& it : items) {
        const std::string& text = out[it.run].first;
        const sections run = split(text);
        if (it.l) ++used[it.l];
        if (it.r) ++used[it.r];
        if (!ok(run)) {
            // Refused or failed: an effect only if it is the intended check.
            const bool named = run.count("config_error") && names_key(text, it.d.key);
            const bool expected = it.r && text.rfind(it.r->outcome, 0) == 0;
            refused << "  " << it.set << ": " << first_line(text) << "\n    ("
                    << (expected ? it.r->reason
                        : named  ? "a config::error naming it"
                                 : "UNEXPECTED")
                    << ")\n";
            EXPECT_TRUE(named || expected)
                << it.set << ": " << first_line(text)
                << "\n  (a refusal must be a config::error naming the parameter, or listed)";
            EXPECT_TRUE(!it.r || expected)
                << it.set << ": expected '" << it.r->outcome << "', got " << first_line(text);
            EXPECT_EQ(it.l, nullptr) << it.set << " is listed as changing nothing, but is refused";
            ++with_effect;
            continue;
        }
        EXPECT_EQ(it.r, nullptr) << it.set << " is listed as refused (" << it.r->outcome
                                 << "), but runs";
        EXPECT_EQ(run.count("mismatch"), 0u) << it.set << " makes V1 differ from golden:\n" << text;
        const std::string d = differences(base, run);
        if (!d.empty()) {
            ++with_effect;
            changed << "  " << it.set << d << "\n";
            EXPECT_EQ(it.l, nullptr) << it.set << " is listed as changing nothing (" << it.l->reason
                                     << "), but changes:" << d;
            continue;
        }
        ++without;
        none << "  " << it.set << ": " << (it.l ? it.l->reason : "NOT LISTED") << "\n";
        if (!it.l) {
            ADD_FAILURE() << it.set << " changes nothing on a 2-frame run (stage records, frame "
                          << "timing, end cycle, masks, LUTs, statistics) and is not listed";
            continue;
        }
        // The reason, checked.
        if (it.l->holds) {
            const std::string why_not = it.l->holds(base, it.d);
            EXPECT_EQ(why_not, "") << it.d.key << ": the reason '" << it.l->reason
                                   << "' does not hold on the baseline";
        }
        if (it.l->acts_under) {
            const sections condition = split(out[it.condition].first);
            EXPECT_TRUE(ok(condition))
                << expand(it.l->acts_under, it.d) << ": " << first_line(out[it.condition].first);
            const std::string under = differences(condition, split(out[it.under].first));
            EXPECT_NE(under, "") << it.set << " changes nothing even with "
                                 << expand(it.l->acts_under, it.d);
            none << "    with " << expand(it.l->acts_under, it.d)
                 << " it changes:" << (under.empty() ? " nothing" : under) << "\n";
        }
        if (it.l->smallest_refused) {
            const std::string& small = out[it.smallest].first;
            EXPECT_TRUE(small.rfind("config_error ", 0) == 0 && names_key(small, it.d.key))
                << it.d.key << " = " << range_ends(it.d).first
                << " is not refused naming it: " << first_line(small);
            none << "    at " << range_ends(it.d).first << ": " << first_line(small) << "\n";
        }
    }
    for (const listed& e : no_effect)
        EXPECT_GT(used[&e], 0) << "no parameter matches the listed '" << e.pattern << "'";
    for (const refusal& e : expected_refusals)
        EXPECT_GT(used[&e], 0) << "no parameter matches the refusal '" << e.pattern << "'";

    double slowest = 0;
    std::string slowest_run;
    for (std::size_t i = 0; i < jobs.size(); ++i)
        if (out[i].second > slowest && out[i].first.rfind("timeout", 0) != 0) {
            slowest = out[i].second;
            for (const auto& [name, j] : job_of)
                if (j == i) slowest_run = name.empty() ? " (baseline)" : name;
        }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << params.size() << " parameters: " << with_effect << " with an effect, " << without
              << " without; " << jobs.size() << " runs in " << wall << " s (slowest " << slowest
              << " s:" << slowest_run << ")\n"
              << "refused (counted as an effect):\n"
              << refused.str() << "changes nothing:\n"
              << none.str() << "changes:\n"
              << changed.str();
}
