#include "sweep/plan.hpp"

#include "config/params.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <set>
#include <tuple>

namespace lnt::sweep {
namespace {

long whole_number(const std::string& option, const std::string& v, long lo, long hi,
                  const std::string& expected) {
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (*end || end == v.c_str() || errno || n < lo || n > hi)
        throw usage_error(option + " '" + v + "': expected " + expected);
    return n;
}

double real_number(const std::string& what, const std::string& v) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (*end || end == v.c_str() || !std::isfinite(d))
        throw usage_error(what + ": '" + v + "' is not a number");
    return d;
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (;;) {
        const std::size_t at = s.find(sep, start);
        parts.push_back(s.substr(start, at - start));
        if (at == std::string::npos) return parts;
        start = at + 1;
    }
}

// KEY=REST of --grid and --range.
std::pair<std::string, std::string> key_and_rest(const std::string& option, const std::string& v,
                                                 const std::string& form) {
    const std::size_t eq = v.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
        throw usage_error(option + " '" + v + "': expected " + form);
    return {v.substr(0, eq), v.substr(eq + 1)};
}

bool is_metric_column(const std::string& c) {
    static const std::set<std::string> whole = {"achieved_fps", "steady_state_fps",
                                                "deadline_misses", "dropped_frames"};
    if (whole.count(c)) return true;
    // STAGE.STAT_UNIT, processing_latency.STAT_UNIT, frame_latency.STAT_UNIT
    const std::size_t dot = c.find('.');
    if (dot == std::string::npos || dot == 0) return false;
    static const std::set<std::string> stats = {"mean_cycles", "min_cycles", "max_cycles",
                                                "mean_us",     "min_us",     "max_us"};
    return stats.count(c.substr(dot + 1)) > 0;
}

objective parse_objective(const std::string& text) {
    objective o;
    o.column = text;
    for (const char* prefix : {"min:", "max:"})
        if (text.rfind(prefix, 0) == 0) {
            o.maximise = prefix[1] == 'a';
            o.column = text.substr(4);
        }
    if (!is_metric_column(o.column))
        throw usage_error("--pareto: '" + text +
                          "' is not a results.csv metric (achieved_fps, steady_state_fps, "
                          "deadline_misses, dropped_frames, or STAGE|processing_latency|"
                          "frame_latency.mean|min|max_cycles|us; max: to maximise)");
    return o;
}

// --grid's KEY: a key, `input`, or a tie KEY1,KEY2,... of parameters.
void check_grid_key(const std::string& key) {
    const std::vector<std::string> keys = split(key, ',');
    std::set<std::string> seen;
    for (const std::string& k : keys) {
        if (k.empty()) throw usage_error("--grid '" + key + "': an empty key in the tie");
        if (k == input_axis && keys.size() > 1)
            throw usage_error("--grid '" + key + "': input cannot be tied to parameters");
        if (!seen.insert(k).second)
            throw usage_error("--grid '" + key + "': '" + k + "' is tied twice");
    }
}

// The grid's value `v` set in point `p` for a variant declaring `d`: each key it declares, or
// the point's input.
void set_grid_value(point& p, const grid_axis& g, const std::string& v, const declared_params& d) {
    if (g.key == input_axis) {
        p.input = v;
        return;
    }
    for (const std::string& k : grid_keys(g))
        if (d.count(k)) p.sets.emplace_back(k, v);
}

// `value` of the parameter `key` declared `d` (`origin`: the option that gives it), read and
// range-checked by a registry as the point's run reads it, so that a value refused here would
// fail every point that sets it. A real's bounds are read back from the listing's 12
// significant digits.
void check_value(const std::string& key, const param_decl& d, const std::string& value,
                 const std::string& origin) {
    if (d.range.empty()) return;
    config::registry reg;
    try {
        reg.set(key, value, origin);
        const std::size_t comma = d.range.find(", ");
        const bool bounded =
            d.range.front() == '[' && d.range.back() == ']' && comma != std::string::npos;
        const std::string lo = bounded ? d.range.substr(1, comma - 1) : "";
        const std::string hi = bounded ? d.range.substr(comma + 2, d.range.size() - comma - 3) : "";
        if (d.type == "int" && bounded)
            reg.get_int(key, std::stoll(lo), std::stoll(lo), std::stoll(hi), "");
        else if (d.type == "real" && bounded)
            reg.get_real(key, std::stod(lo), std::stod(lo), std::stod(hi), "");
        else if (d.type == "bool")
            reg.get_bool(key, false, "");
        else if (d.type == "string")
            reg.get_string(key, value, split(d.range, '|'), "");
    } catch (const config::error& e) {
        throw usage_error(e.what());
    }
}

// A range's bound as the registry reads it: a whole number for an int (one past int64_t's
// reach is refused as the registry refuses it), every digit for a real.
std::string bound_text(double v, bool whole) {
    if (whole && std::fabs(v) < 0x1.0p62) return std::to_string(int64_t(v));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

} // namespace

std::vector<std::string> grid_keys(const grid_axis& g) {
    return split(g.key, ',');
}

const std::string& point_input(const sweep_options& o, const point& p) {
    return p.input.empty() ? o.input : p.input;
}

std::string swept_value(const point& p, const std::string& key) {
    if (key == input_axis) return p.input;
    for (const auto& [k, v] : p.sets)
        if (k == key) return v;
    return "";
}

sweep_options parse_options(const std::vector<std::string>& args) {
    sweep_options o;
    std::set<std::string> keys;
    auto new_key = [&](const std::string& option, const std::string& key) {
        if (!keys.insert(key).second) throw usage_error(option + ": '" + key + "' is swept twice");
    };
    bool seed_given = false, input_given = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= args.size()) throw usage_error(a + " needs a value");
            return args[++i];
        };
        if (a == "-h" || a == "--help") {
            o.help = true; // whatever else is given, as CLI11 does for the other commands
            return o;
        } else if (a == "--variant") {
            if (!o.variants.empty()) throw usage_error("--variant given twice: use V1,V2");
            for (const std::string& v : split(value(), ',')) {
                if (v.empty()) throw usage_error("--variant: an empty variant name");
                if (v == "golden" || v == "all")
                    throw usage_error("--variant " + v +
                                      ": a sweep times simulated variants, name them");
                if (std::find(o.variants.begin(), o.variants.end(), v) != o.variants.end())
                    throw usage_error("--variant: '" + v + "' is named twice");
                o.variants.push_back(v);
            }
        } else if (a == "--grid") {
            const auto [key, rest] = key_and_rest(a, value(), "KEY=A,B,C");
            check_grid_key(key);
            for (const std::string& k : split(key, ',')) new_key(a, k);
            grid_axis g{key, split(rest, ',')};
            std::set<std::string> seen;
            for (const std::string& v : g.values) {
                if (v.empty()) throw usage_error("--grid " + key + ": an empty value");
                if (!seen.insert(v).second)
                    throw usage_error("--grid " + key + ": '" + v + "' is given twice");
            }
            o.grid.push_back(std::move(g));
        } else if (a == "--random")
            o.random_points = int(whole_number(a, value(), 1, 1000000, "a number of points >= 1"));
        else if (a == "--seed") {
            const std::string v = value();
            char* end = nullptr;
            errno = 0;
            o.seed = std::strtoull(v.c_str(), &end, 10);
            if (*end || end == v.c_str() || errno || v[0] == '-')
                throw usage_error("--seed '" + v + "': expected a whole number >= 0");
            seed_given = true;
        } else if (a == "--range") {
            const auto [key, rest] = key_and_rest(a, value(), "KEY=LO:HI");
            const std::vector<std::string> bounds = split(rest, ':');
            if (bounds.size() != 2) throw usage_error("--range " + key + ": expected LO:HI");
            if (key == input_axis)
                throw usage_error("--range input: the input is swept by --grid input=SRC,SRC");
            new_key(a, key);
            random_range r{key, real_number("--range " + key + " LO", bounds[0]),
                           real_number("--range " + key + " HI", bounds[1])};
            if (r.lo > r.hi)
                throw usage_error("--range " + key + ": LO " + bounds[0] + " > HI " + bounds[1]);
            o.ranges.push_back(r);
        } else if (a == "--input") {
            input_given = true;
            o.input = value();
            if (o.input.empty()) throw usage_error("--input '': expected a source");
        } else if (a == "--frames")
            o.frames =
                int(whole_number(a, value(), 1, 10000000, "a whole number in [1, 10000000]"));
        else if (a == "-j")
            o.jobs = int(whole_number(a, value(), 1, 1024, "a number of processes >= 1"));
        else if (a == "--out") {
            o.out = value();
            if (o.out.empty()) throw usage_error("--out '': expected an output directory");
        } else if (a == "--pareto") {
            if (!o.pareto.empty()) throw usage_error("--pareto given twice: use OBJ1,OBJ2");
            for (const std::string& c : split(value(), ',')) o.pareto.push_back(parse_objective(c));
            if (o.pareto.size() < 2) throw usage_error("--pareto needs two objectives or more");
        } else if (a == "--backend") {
            const std::string v = value();
            if (v == "local")
                o.backend = sweep_options::backend_kind::local;
            else if (v == "slurm")
                o.backend = sweep_options::backend_kind::slurm;
            else
                throw usage_error("--backend '" + v + "': expected local or slurm");
        } else if (a == "--points-per-task")
            o.points_per_task =
                int(whole_number(a, value(), 1, 10000000, "a number of points >= 1"));
        else if (a == "--slurm-opt") {
            o.sbatch_options.push_back(value());
            if (o.sbatch_options.back().empty())
                throw usage_error("--slurm-opt '': expected an sbatch option");
        } else if (a == "--campaign")
            o.campaign =
                int(whole_number(a, value(), 1, 1000000, "a number of upsets >= 1 (a variant)"));
        else if (a == "--targets") {
            if (!o.targets.empty()) throw usage_error("--targets given twice: use MEM1,MEM2");
            for (const std::string& t : split(value(), ',')) {
                if (t.empty()) throw usage_error("--targets: an empty memory name");
                if (std::find(o.targets.begin(), o.targets.end(), t) != o.targets.end())
                    throw usage_error("--targets: '" + t + "' is named twice");
                o.targets.push_back(t);
            }
        } else
            throw usage_error("unknown option '" + a + "' for 'sweep'");
    }
    if (o.variants.empty()) throw usage_error("sweep needs --variant V[,V...]");
    if (o.out.empty()) throw usage_error("sweep needs --out DIR");
    if (o.random_points && o.ranges.empty())
        throw usage_error("--random draws the --range parameters: give at least one");
    if (!o.random_points && !o.ranges.empty())
        throw usage_error("--range is drawn by --random N: give it");
    if (input_given && keys.count(input_axis))
        throw usage_error("--input and --grid input=...: give the sources in one of them");
    const bool slurm = o.backend == sweep_options::backend_kind::slurm;
    if (slurm && o.jobs)
        throw usage_error("-j is the local backend's: a Slurm task runs as many points at once "
                          "as the CPUs it is given (--slurm-opt --cpus-per-task=N)");
    if (!slurm && o.points_per_task)
        throw usage_error("--points-per-task is the Slurm backend's: give --backend slurm");
    if (!slurm && !o.sbatch_options.empty())
        throw usage_error("--slurm-opt is the Slurm backend's: give --backend slurm");
    if (o.campaign) {
        if (o.targets.empty()) throw usage_error("--campaign N needs --targets MEM[,MEM...]");
        if (!o.grid.empty() || o.random_points || !o.pareto.empty())
            throw usage_error("--campaign runs upsets, not parameter points: leave out --grid, "
                              "--random and --pareto");
        if (!o.frames) o.frames = campaign_default_frames;
        return o;
    }
    if (!o.targets.empty()) throw usage_error("--targets names what --campaign N hits: give it");
    if (seed_given && !o.random_points)
        throw usage_error("--seed seeds --random or --campaign: give one");
    return o;
}

std::vector<std::string> swept_keys(const sweep_options& o) {
    std::vector<std::string> keys;
    for (const grid_axis& g : o.grid)
        for (const std::string& k : grid_keys(g)) keys.push_back(k);
    for (const random_range& r : o.ranges) keys.push_back(r.key);
    return keys;
}

std::string real_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::vector<point> expand(const sweep_options& o,
                          const std::map<std::string, declared_params>& by_variant) {
    auto declaring = [&](const std::string& key) {
        std::vector<const param_decl*> found;
        for (const std::string& v : o.variants) {
            const declared_params& d = by_variant.at(v);
            const auto it = d.find(key);
            if (it != d.end()) found.push_back(&it->second);
        }
        return found;
    };
    std::string names;
    for (const std::string& v : o.variants) names += (names.empty() ? "" : ", ") + v;
    for (const std::string& key : swept_keys(o))
        if (key != input_axis && declaring(key).empty())
            throw usage_error("unknown parameter '" + key + "': not a parameter of " + names +
                              " (lnt-sim params --variant " + o.variants.front() + " lists them)");
    // Every grid value as each variant declaring its key takes it: a value out of range fails
    // every point that sets it, so it is bad input, as an unknown key is.
    for (const grid_axis& g : o.grid)
        if (g.key != input_axis)
            for (const std::string& key : grid_keys(g))
                for (const param_decl* d : declaring(key))
                    for (const std::string& v : g.values) check_value(key, *d, v, "--grid");
    // A range's type decides how it is drawn: whole numbers need whole bounds.
    std::vector<bool> whole(o.ranges.size());
    for (std::size_t r = 0; r < o.ranges.size(); ++r) {
        const random_range& range = o.ranges[r];
        for (const param_decl* d : declaring(range.key)) {
            if (d->type != "int" && d->type != "real")
                throw usage_error("--range " + range.key + ": a " + d->type +
                                  " parameter cannot be drawn from a range");
            if (d->type == "int") whole[r] = true;
        }
        if (whole[r] && (range.lo != std::floor(range.lo) || range.hi != std::floor(range.hi)))
            throw usage_error("--range " + range.key + ": an int parameter needs whole bounds");
        for (const param_decl* d : declaring(range.key)) {
            check_value(range.key, *d, bound_text(range.lo, whole[r]), "--range LO");
            check_value(range.key, *d, bound_text(range.hi, whole[r]), "--range HI");
        }
    }
    // The draws, from the seed alone (std::mt19937_64's sequence is fixed by the standard; the
    // mapping to the range is ours, so no library's distribution changes it).
    std::vector<std::vector<std::string>> draws;
    std::mt19937_64 gen(o.seed);
    for (int n = 0; n < o.random_points; ++n) {
        std::vector<std::string> draw;
        for (std::size_t r = 0; r < o.ranges.size(); ++r) {
            const random_range& range = o.ranges[r];
            const uint64_t x = gen();
            if (whole[r]) {
                const uint64_t span = uint64_t(range.hi - range.lo) + 1;
                draw.push_back(std::to_string(int64_t(range.lo) + int64_t(x % span)));
            } else {
                const double unit = double(x >> 11) * 0x1.0p-53; // [0, 1)
                draw.push_back(real_text(range.lo + (range.hi - range.lo) * unit));
            }
        }
        draws.push_back(std::move(draw));
    }
    if (draws.empty()) draws.emplace_back();

    std::vector<point> points;
    std::set<std::tuple<std::string, std::vector<std::pair<std::string, std::string>>, std::string>>
        listed;
    for (const std::string& v : o.variants) {
        const declared_params& d = by_variant.at(v);
        std::vector<std::size_t> at(o.grid.size(), 0); // the odometer over the grid
        for (bool more = true; more;) {
            for (const std::vector<std::string>& draw : draws) {
                point p{v, {}, {}};
                for (std::size_t g = 0; g < o.grid.size(); ++g)
                    set_grid_value(p, o.grid[g], o.grid[g].values[at[g]], d);
                for (std::size_t r = 0; r < o.ranges.size(); ++r)
                    if (d.count(o.ranges[r].key)) p.sets.emplace_back(o.ranges[r].key, draw[r]);
                if (listed.emplace(p.variant, p.sets, p.input).second)
                    points.push_back(std::move(p));
            }
            more = false;
            for (std::size_t g = o.grid.size(); g-- > 0;) {
                if (++at[g] < o.grid[g].values.size()) {
                    more = true;
                    break;
                }
                at[g] = 0;
            }
        }
    }
    return points;
}

} // namespace lnt::sweep
