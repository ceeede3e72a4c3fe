// lnt-sim: the command line. Users' scripts rely on this contract (README, "Command line").
#include "cli/children.hpp"
#include "cli/interrupt.hpp"
#include "config/params.hpp"
#include "lnt/float_ref.hpp"
#include "lnt/golden.hpp"
#include "models/common/trace.hpp"
#include "report/compare.hpp"
#include "report/report.hpp"
#include "report/summary.hpp"
#include "streams/streams.hpp"
#include "sweep/sweep.hpp"
#include "testbench/reports.hpp"
#include "testbench/testbench.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <unistd.h>
#include <vector>

namespace {

using namespace lnt;

const char* usage_text = R"(usage:
  lnt-sim run   [--variant golden|VARIANT|all] [--input SRC] [--frames N] [--resize]
                [--overlay] [--trace] [--trace-level LEVEL]
                [--truth DIR [--truth-name PATTERN] [--truth-invert]] [--roi-valid FILE]
                [--inject FAULT]... [--config FILE] [--set KEY=VALUE]... [-j N] --out DIR
  lnt-sim bench [--variant golden|VARIANT] [--input SRC] [--frames N] [--resize]
                [--roi-valid FILE] [--config FILE] [--set KEY=VALUE]...
  lnt-sim compare OLD NEW [--tolerance PERCENT]
  lnt-sim params [--variant golden|VARIANT|all] [--config FILE] [--set KEY=VALUE]...
  lnt-sim map --variant VARIANT [--config FILE] [--set KEY=VALUE]...
  lnt-sim help [COMMAND]        (or lnt-sim COMMAND --help: every option described)
  lnt-sim --version

Options take their value as --opt VALUE or --opt=VALUE.
VARIANT: a simulated variant (lnt-sim help lists them).
SRC: a directory of images (sorted by name), a video file, an image, or synthetic[:SEED]
(the default: procedural terrain with ground truth, 30 frames unless --frames says;
synthetic:SEED:depth=N paints the ROI with exactly N histogram keys, 1..4096).
FAULT: flip:MEMORY:BYTE:BIT@CYCLE, cdma-drop@N, cdma-flip:BIT@N, mailbox:NAME@N or
fsl:LINK[:BIT]@N (lnt-sim map names the memories, mailboxes and FSL links). Exit codes of
run: 0 every output identical to golden, 3 an output differs, 4 a unit detected an error or
the run hung.
--variant all: golden runs in this process, each simulated variant in a process of its own,
N at a time (-j N; default: the number of CPUs); the exit code is the worst variant's (4 over
3 over 0); any variant's error fails the run, naming it, and leaves no output.
--out DIR: a new or empty directory, or a previous lnt-sim output (its summary.json says so),
whose outputs are replaced whole (other files in DIR are left alone); another non-empty
directory is refused.
PATTERN: [IMAGE=]MASK, a mask's name from its image's (without extensions), each side with
one * for the part they share (img_*=mask_*: img_332 -> mask_332; mask_*: a -> mask_a); a
mask named like its image is taken too. --truth-invert: the masks mark obstacles.
LEVEL (--trace-level, which implies --trace): what DIR/V/trace.json holds: stages (each
unit's stages and jobs, the camera's frames), transfers (the default; also co-processor
calls, V3 module rows, CDMA copies and mailbox words) or all (also every bus transaction).
FILE (--config): TOML, key = value lines or [tables] (lnt-sim params lists the keys).
OLD, NEW: run directories (their summary.json) or summary.json files.
)";

// The variants this build has, one a line.
std::string variant_list() {
    std::string s = "Variants:";
    for (const variants::variant_entry& e : variants::registry())
        s += "\n  " + e.name + ": " + e.description;
    return s + "\n";
}

// The usage text and the variants this build has.
std::string usage() {
    std::string s = usage_text;
    s.insert(s.find("  lnt-sim help"), sweep::usage_lines);
    return s + variant_list();
}

struct usage_error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct options {
    std::string argv0;
    std::string command_line; // as typed, for the summary
    std::string command;
    std::string help_for; // `help COMMAND`, `COMMAND --help`: print that command's help
    std::string variant = "golden";
    std::string input = "synthetic";
    std::string out;
    std::string config_file;
    std::vector<std::string> sets;
    std::vector<std::string> positional;
    streams::stream_options stream;
    bool overlay = false;
    bool trace = false; // --trace, or implied by --trace-level
    models::trace::level trace_level = models::trace::level::transfers;
    double tolerance = 0;
    std::vector<std::string> inject; // as given, for a child process of --variant all
    std::vector<testbench::fault_spec> faults;
    int jobs = 0; // -j: children at once with --variant all; 0: the number of CPUs
    // --child-of-all (internal): this process runs one variant of a --variant all run. Keys
    // and fault targets under another registered variant's name are that variant's process's
    // to check and use; this one takes them and leaves them alone.
    bool child_of_all = false;
};

// Shell-quotes what needs it, for the command line in the summary.
std::string quoted(const std::string& a) {
    if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_-+=.,:/@%") == std::string::npos)
        return a;
    std::string q = "'";
    for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

const std::vector<std::string>& known_variants() {
    static const std::vector<std::string> v = [] {
        std::vector<std::string> names = {"golden"};
        for (const std::string& s : testbench::simulated_variants()) names.push_back(s);
        return names;
    }();
    return v;
}

// The commands of command_app; sweep, which reads its own options, is in every_command.
const std::vector<std::string> commands = {"run", "bench", "compare", "params", "map"};
const std::vector<std::string> every_command = {"run",    "bench", "compare",
                                                "params", "map",   "sweep"};

std::string joined(const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
    return s;
}

// `names` and all, which run takes besides them.
std::vector<std::string> with_all(std::vector<std::string> names) {
    names.push_back("all");
    return names;
}

// "a", "a or b", "a, b or c".
std::string alternatives(const std::vector<std::string>& names) {
    std::string s;
    for (std::size_t i = 0; i < names.size(); ++i)
        s += (i ? i + 1 == names.size() ? " or " : ", " : "") + names[i];
    return s;
}

// "; did you mean 'X'?" when `word` looks like a typo of one of `candidates`.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
    const std::string meant = config::nearest(word, candidates);
    return meant.empty() ? "" : "; did you mean '" + meant + "'?";
}

// One command's options, bound to `o`; its help() is `lnt-sim COMMAND --help`. CLI11 reads
// --opt VALUE and --opt=VALUE; what it does not know is left for unknown_argument_error to
// name (with a suggestion). The numbers are bound to nothing: `parse` checks each as typed,
// so that its error quotes it.
std::unique_ptr<CLI::App> command_app(const std::string& command, options& o) {
    static const std::map<std::string, std::string> what = {
        {"run", "Runs golden, a simulated variant or all of them on a stream and writes their "
                "outputs into DIR."},
        {"bench", "Times golden or a simulated variant on a stream; prints one JSON line, "
                  "writes nothing."},
        {"compare", "Compares the cycles of two runs per variant and stage; exits 1 beyond the "
                    "tolerance."},
        {"params", "Lists every parameter with its value, default, range, origin and "
                   "description."},
        {"map", "Prints a simulated variant's address map and what faults can name."}};
    auto app = std::make_unique<CLI::App>(what.at(command), "lnt-sim " + command);
    app->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); // as before
    app->allow_extras();
    app->set_help_flag("-h,--help", "print this help and exit");
    app->get_formatter()->column_width(26);
    // One value an occurrence, every occurrence kept (in order: later --set wins).
    const auto repeatable = [](CLI::Option* opt) {
        opt->expected(1)->allow_extra_args(false)->multi_option_policy(
            CLI::MultiOptionPolicy::TakeAll);
    };
    const bool streams = command == "run" || command == "bench";
    std::string footer;
    if (command == "compare") {
        app->add_option("runs", o.positional,
                        "OLD NEW: two run directories (their summary.json) or summary.json files")
            ->type_name("OLD NEW");
        app->add_option("--tolerance",
                        "a stage (or the frame latency) differing by more than this percentage "
                        "fails the comparison (default 0)")
            ->type_name("PERCENT");
        app->footer("Exit codes: 0 within the tolerance, 1 beyond it or a stage in one run only.");
        return app;
    }
    const char* variant_help = command == "map" ? "the simulated variant (required; below)"
                               : command == "bench"
                                   ? "golden (the default) or a simulated variant (below)"
                                   : "golden (the default), a simulated variant (below) or all";
    app->add_option("--variant", o.variant, variant_help)->type_name("VARIANT");
    if (streams) {
        app->add_option("--input", o.input,
                        "images (a directory), a video, an image or synthetic[:SEED] (the "
                        "default; below)")
            ->type_name("SRC");
        app->add_option("--frames", "at most N frames of the input")->type_name("N");
        app->add_flag("--resize", o.stream.resize,
                      "centre-crop frames of another size to 4:3 and resize them");
        app->add_option("--roi-valid", o.stream.roi_valid_file,
                        "the proximity sensor's verdict a frame: 1/0 or valid/invalid a line")
            ->type_name("FILE");
    }
    if (command == "run") {
        app->add_flag("--overlay", o.overlay,
                      "also write DIR/V/overlay/NNNN.png: navigable pixels tinted, horizon");
        app->add_flag("--trace", o.trace,
                      "also write DIR/V/trace.json (Chrome trace events; size: README)");
        app->add_option("--trace-level",
                        "stages, transfers (the default) or all: what trace.json holds (below; "
                        "implies --trace)")
            ->type_name("LEVEL");
        app->add_option("--truth", o.stream.truth_dir,
                        "ground-truth masks, named like the images (nonzero = navigable)")
            ->type_name("DIR");
        app->add_option("--truth-name", o.stream.truth_name,
                        "[IMAGE=]MASK: a mask's name from its image's (below)")
            ->type_name("PATTERN");
        app->add_flag("--truth-invert", o.stream.truth_invert,
                      "the masks mark obstacles (nonzero = not navigable)");
        repeatable(app->add_option("--inject", o.inject,
                                   "plant a fault in the simulated variant (repeatable; below)")
                       ->type_name("FAULT"));
    }
    app->add_option("--config", o.config_file,
                    "parameters from a TOML file: key = value lines, [tables]")
        ->type_name("FILE");
    repeatable(app->add_option("--set", o.sets,
                               "set a parameter, after --config (repeatable; see lnt-sim params)")
                   ->type_name("KEY=VALUE"));
    if (command == "run") {
        app->add_option("-j",
                        "with --variant all: N variants' processes at once (default: the CPUs)")
            ->type_name("N");
        app->add_option("--out", o.out, "the output directory (required; below)")->type_name("DIR");
    }
    if (command == "run" || command == "params")
        app->add_flag("--child-of-all", o.child_of_all)->group(""); // internal: not listed
    if (streams)
        footer += "SRC: a directory of images (sorted by name), a video file, an image, or "
                  "synthetic[:SEED]\n(the default: procedural terrain with ground truth, 30 "
                  "frames unless --frames says;\nsynthetic:SEED:depth=N paints the ROI with "
                  "exactly N histogram keys, 1..4096).\n";
    if (command == "run")
        footer +=
            "FAULT: flip:MEMORY:BYTE:BIT@CYCLE, cdma-drop@N, cdma-flip:BIT@N, mailbox:NAME@N or\n"
            "fsl:LINK[:BIT]@N (lnt-sim map names the memories, mailboxes and FSL links).\n"
            "PATTERN: [IMAGE=]MASK, each side with one * for the part they share\n"
            "(img_*=mask_*: img_332 -> mask_332; mask_*: a -> mask_a).\n"
            "LEVEL: stages (each unit's stages and jobs, the camera's frames), transfers (also\n"
            "co-processor calls, V3 module rows, CDMA copies, mailbox words) or all (also every\n"
            "bus transaction).\n"
            "--out DIR: a new or empty directory, or a previous lnt-sim output, whose outputs\n"
            "(summary.*, golden/, each variant's directory) are replaced whole; other files\n"
            "in DIR are left alone; any other non-empty directory is refused.\n"
            "Exit codes: 0 every output identical to golden, 3 an output differs, 4 a unit\n"
            "detected an error or the run hung; with --variant all the worst variant's.\n";
    app->footer(footer + variant_list());
    return app;
}

// The names of a command's options that users may type, for suggestions.
std::vector<std::string> option_names(const CLI::App& app) {
    std::vector<std::string> names;
    for (const CLI::Option* opt : app.get_options()) {
        if (opt->get_group().empty()) continue; // internal
        for (const std::string& n : opt->get_lnames()) names.push_back("--" + n);
        for (const std::string& n : opt->get_snames()) names.push_back("-" + n);
    }
    return names;
}

// What CLI11 left: an option `command` has no such name for (with the option meant, or the
// commands that have it), or an argument it takes none of.
std::string unknown_argument_error(const std::string& command, const std::string& arg,
                                   const CLI::App& app) {
    if (arg.size() < 2 || arg[0] != '-' || arg == "--") // "--": what follows is no option
        return "unexpected argument '" + arg + "' for '" + command + "'";
    const std::string name = arg.substr(0, arg.find('=')); // --fraems=3: --fraems
    std::string message = "unknown option '" + name + "' for '" + command + "'";
    const std::string meant = did_you_mean(name, option_names(app));
    if (!meant.empty()) return message + meant;
    std::vector<std::string> others;
    for (const std::string& c : commands) {
        options scratch;
        const std::vector<std::string> names = option_names(*command_app(c, scratch));
        if (c != command && std::find(names.begin(), names.end(), name) != names.end())
            others.push_back(c);
    }
    if (!others.empty()) {
        message += " (an option of ";
        for (std::size_t i = 0; i < others.size(); ++i)
            message += (i ? i + 1 == others.size() ? " and " : ", " : "") + others[i];
        message += ")";
    }
    return message;
}

// A CLI11 parse error in our words: "--out: 1 required DIR missing" is "--out needs a value";
// "Could not convert: --resize = maybe" (only a switch converts its value) names the switch.
std::string parse_error_text(const std::string& command, const CLI::ParseError& e) {
    const std::string what = e.what();
    const auto colon = what.find(": ");
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && colon != std::string::npos &&
        what.find(" required ", colon) != std::string::npos)
        return what.substr(0, colon) + " needs a value";
    const std::string not_converted = "Could not convert: ";
    const auto eq = what.find(" = ");
    if (dynamic_cast<const CLI::ConversionError*>(&e) && what.rfind(not_converted, 0) == 0 &&
        eq != std::string::npos)
        return what.substr(not_converted.size(), eq - not_converted.size()) + " '" +
               what.substr(eq + 3) + "': a switch takes no value (or true or false)";
    return command + ": " + what;
}

// A whole number in [lo, hi], or the usage error `expected`.
long whole_number(const std::string& option, const std::string& v, long lo, long hi,
                  const std::string& expected) {
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (*end || end == v.c_str() || n < lo || n > hi)
        throw usage_error(option + " '" + v + "': expected " + expected);
    return n;
}

options parse(int argc, char** argv) {
    if (argc < 2) throw usage_error("no command given");
    options o;
    o.argv0 = argv[0];
    for (int i = 0; i < argc; ++i) o.command_line += (i ? " " : "") + quoted(argv[i]);
    o.command = argv[1];
    if (o.command == "--version") {
        if (argc > 2) throw usage_error("--version takes no arguments");
        return o;
    }
    if (o.command == "help" || o.command == "--help" || o.command == "-h") {
        o.command = "help";
        if (argc == 3 &&
            std::find(every_command.begin(), every_command.end(), argv[2]) != every_command.end())
            o.help_for = argv[2];
        else if (argc > 2)
            throw usage_error("help takes no arguments, or a command (" + joined(every_command) +
                              "): not '" + std::string(argv[2]) + "'" +
                              did_you_mean(argv[2], every_command));
        return o;
    }
    if (std::find(commands.begin(), commands.end(), o.command) == commands.end())
        throw usage_error("unknown command '" + o.command + "'" +
                          did_you_mean(o.command, every_command));
    const std::unique_ptr<CLI::App> app = command_app(o.command, o);
    try {
        app->parse(argc - 1, argv + 1);
    } catch (const CLI::CallForHelp&) {
        o.help_for = o.command;
        return o;
    } catch (const CLI::ParseError& e) {
        throw usage_error(parse_error_text(o.command, e));
    }
    const std::vector<std::string> left = app->remaining();
    if (!left.empty()) throw usage_error(unknown_argument_error(o.command, left.front(), *app));
    // Every occurrence of an option, the ones a later one overrides too (as before CLI11).
    const auto each = [&](const char* name, const std::function<void(const std::string&)>& check) {
        if (const CLI::Option* opt = app->get_option_no_throw(name))
            for (const std::string& v : opt->results()) check(v);
    };
    // A file or directory: an empty one would reach the file system as "" and its error
    // would name nothing ("': no such file").
    const auto not_empty = [&](const char* name, const char* expected) {
        each(name, [&](const std::string& v) {
            if (v.empty()) throw usage_error(std::string(name) + " '': expected " + expected);
        });
    };
    not_empty("--input", "a directory of images, a video, an image or synthetic[:SEED]");
    not_empty("--roi-valid", "a ROI-validity file");
    not_empty("--truth", "a directory of ground-truth masks");
    not_empty("--config", "a config file");
    not_empty("--out", "an output directory");
    each("--frames", [&](const std::string& v) {
        o.stream.max_frames =
            int(whole_number("--frames", v, 1, 10000000, "a whole number in [1, 10000000]"));
    });
    each("--trace-level", [&](const std::string& v) {
        const auto level = models::trace::level_from_name(v);
        if (!level)
            throw usage_error("--trace-level '" + v + "': expected stages, transfers or all");
        o.trace_level = *level;
        o.trace = true;
    });
    each("-j", [&](const std::string& v) {
        o.jobs = int(whole_number("-j", v, 1, 1024, "a number of processes >= 1"));
    });
    each("--tolerance", [&](const std::string& v) {
        char* end = nullptr;
        o.tolerance = std::strtod(v.c_str(), &end);
        if (*end || end == v.c_str() || !(o.tolerance >= 0))
            throw usage_error("--tolerance '" + v + "': expected a percentage >= 0");
    });
    // A malformed --set is a usage error, as a malformed --frames is; a key no component
    // declares is known only once the variant is elaborated (an error, exit 1).
    for (const std::string& assignment : o.sets) {
        config::registry scratch;
        try {
            scratch.set_override(assignment);
        } catch (const config::error& e) {
            throw usage_error(e.what());
        }
    }
    // A directory where a file is expected: reading it would fail saying less.
    for (const auto& [name, path] :
         {std::pair<const char*, const std::string&>{"--config", o.config_file},
          {"--roi-valid", o.stream.roi_valid_file}}) {
        std::error_code ec;
        if (!path.empty() && std::filesystem::is_directory(path, ec))
            throw std::runtime_error(std::string(name) + " '" + path +
                                     "': a directory, not a file");
    }
    for (const std::string& f : o.inject) {
        try {
            o.faults.push_back(testbench::parse_fault(f));
        } catch (const config::error& e) {
            throw usage_error(e.what());
        }
    }

    if (o.command == "run" && o.out.empty()) throw usage_error("run needs --out DIR");
    // Options that would change nothing: said, not ignored.
    if (o.stream.resize && streams::is_synthetic_source(o.input))
        throw usage_error("--resize fits images to lnt.width x lnt.height: the synthetic stream "
                          "is made at that size (leave --resize out)");
    const CLI::Option* jobs_option = app->get_option_no_throw("-j"); // run's alone
    if (jobs_option && jobs_option->count() && o.variant != "all")
        throw usage_error("-j runs --variant all's processes N at once: --variant " + o.variant +
                          " is one process (leave -j out)");
    if (o.trace && o.variant == "golden")
        throw usage_error(std::string(app->count("--trace") ? "--trace" : "--trace-level") +
                          " records a simulated variant's schedule: use --variant " +
                          alternatives(with_all(testbench::simulated_variants())));
    if (!o.faults.empty() && o.variant == "golden")
        throw usage_error("--inject plants faults in a simulated variant: use --variant " +
                          alternatives(with_all(testbench::simulated_variants())));
    if (o.command == "map" && o.variant == "golden")
        throw usage_error("map lists a simulated variant's address map: use --variant " +
                          alternatives(testbench::simulated_variants()));
    if (o.child_of_all && (o.variant == "golden" || o.variant == "all"))
        throw usage_error("--child-of-all runs one simulated variant of a --variant all run");
    if (o.command == "compare" && o.positional.size() != 2)
        throw usage_error("compare needs two runs: OLD NEW");
    const auto& names = known_variants();
    const bool all_ok = o.command == "run" || o.command == "params";
    // "map" and "bench" take one variant; "map" no golden. The list says what this command
    // takes.
    if (o.command != "compare" && !(all_ok && o.variant == "all") &&
        std::find(names.begin(), names.end(), o.variant) == names.end()) {
        std::vector<std::string> taken =
            o.command == "map" ? testbench::simulated_variants() : names;
        if (all_ok) taken.push_back("all");
        throw usage_error("unknown variant '" + o.variant + "' (" + o.command + " takes " +
                          alternatives(taken) + ")" + did_you_mean(o.variant, names));
    }
    return o;
}

// What a child process of --variant all (run or params) is given besides its own --variant,
// --out and --child-of-all: every other option of this run, as parse read it.
std::vector<std::string> child_arguments(const options& o) {
    std::vector<std::string> a;
    const auto add = [&a](const char* name, const std::string& value) {
        if (!value.empty()) a.insert(a.end(), {name, value});
    };
    if (o.command == "run") {
        add("--input", o.input);
        if (o.stream.max_frames > 0) add("--frames", std::to_string(o.stream.max_frames));
        if (o.stream.resize) a.push_back("--resize");
        add("--roi-valid", o.stream.roi_valid_file);
        if (o.overlay) a.push_back("--overlay");
        if (o.trace) a.insert(a.end(), {"--trace-level", models::trace::level_name(o.trace_level)});
        add("--truth", o.stream.truth_dir);
        add("--truth-name", o.stream.truth_name);
        if (o.stream.truth_invert) a.push_back("--truth-invert");
        for (const std::string& f : o.inject) add("--inject", f);
    }
    add("--config", o.config_file);
    for (const std::string& s : o.sets) a.insert(a.end(), {"--set", s});
    return a;
}

std::vector<std::string> simulated(const options& o) {
    if (o.variant == "all") return testbench::simulated_variants();
    if (o.variant == "golden") return {};
    return {o.variant};
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

// --out DIR. lnt-sim writes into a new or empty directory, or over its own previous output
// (DIR/summary.json is an lnt-sim summary), which it replaces whole: summary.*, DIR/golden and
// every variant's directory. Any other directory's files are the user's: a run into it is
// refused, so that none of them is replaced or mixed with the outputs. Files of the user's
// beside a previous output (a config, a ROI file) are left alone.

// What lnt-sim leaves in DIR for the length of a run, or after a killed one: staging
// directories (.V.partial-PID), a replaced output (V.old-PID), a file being written
// (summary.json.tmp-PID).
bool transient_entry(const std::string& name) {
    const auto ends_in_pid = [&name](const std::string& marker) {
        const auto at = name.rfind(marker);
        return at != std::string::npos && at + marker.size() < name.size() &&
               name.find_first_not_of("0123456789", at + marker.size()) == std::string::npos;
    };
    return (name[0] == '.' && ends_in_pid(".partial-")) || ends_in_pid(".old-") ||
           ends_in_pid(".tmp-");
}

// The variants (golden included) of the lnt-sim run whose output `dir` holds, as its
// summary.json names them; nothing when `dir` holds no lnt-sim summary.
std::optional<std::vector<std::string>> previous_output(const std::string& dir) {
    nlohmann::json s;
    try {
        s = nlohmann::json::parse(read_text(dir + "/summary.json"));
    } catch (const std::exception&) {
        return std::nullopt;
    }
    if (!s.is_object() || !s.contains("run") || !s["run"].is_object() ||
        !s["run"].contains("command") || !s["run"]["command"].is_string())
        return std::nullopt;
    std::vector<std::string> names;
    if (s["run"].contains("variants") && s["run"]["variants"].is_array())
        for (const nlohmann::json& n : s["run"]["variants"])
            if (n.is_string()) names.push_back(n.get<std::string>());
    return names;
}

// Before anything is read or written: DIR absent, empty or a previous output.
void check_output_dir(const std::string& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) return; // made, or refused by staged_dir
    std::vector<std::string> held;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (!transient_entry(name)) held.push_back(name);
    }
    if (ec)
        throw std::runtime_error(dir + ": cannot list the output directory (" + ec.message() + ")");
    if (held.empty() || previous_output(dir)) return;
    std::sort(held.begin(), held.end());
    std::string names;
    for (std::size_t i = 0; i < held.size() && i < 3; ++i)
        names += (i ? ", '" : "'") + held[i] + "'";
    if (held.size() > 3) names += " and " + std::to_string(held.size() - 3) + " more";
    throw std::runtime_error(dir + ": not empty and not an lnt-sim output (it holds " + names +
                             "; no lnt-sim summary.json): give --out a new or empty directory, "
                             "or a previous run's");
}

// Once this run's outputs (`written`: golden and the variants it ran) are in place: the
// previous output's others go (DIR/golden after a --variant v1 run into an `all` run's
// directory), so that DIR holds this run's outputs only.
void remove_stale_outputs(const std::string& dir, const std::vector<std::string>& written) {
    std::vector<std::string> candidates = known_variants();
    if (const auto previous = previous_output(dir))
        candidates.insert(candidates.end(), previous->begin(), previous->end());
    for (const std::string& name : candidates) {
        // A summary's names are data: only a plain name is a directory of DIR's.
        if (name.empty() || name[0] == '.' || name.find('/') != std::string::npos ||
            std::find(written.begin(), written.end(), name) != written.end())
            continue;
        const std::filesystem::path stale = std::filesystem::path(dir) / name;
        std::error_code ec;
        if (!std::filesystem::is_directory(stale, ec)) continue;
        std::filesystem::remove_all(stale, ec);
        if (ec)
            throw std::runtime_error(stale.string() +
                                     ": cannot remove the previous run's output (" + ec.message() +
                                     ")");
    }
}

// The registered variant a parameter key or fault target is under ("v1.pu0.pipeline": v1);
// empty for the others (lnt.*, sim.*, a CDMA fault's empty target).
std::string owning_variant(const std::string& key) {
    const std::string first = key.substr(0, key.find('.'));
    const auto& sims = testbench::simulated_variants();
    return std::find(sims.begin(), sims.end(), first) != sims.end() ? first : "";
}

// In a child of --variant all: a key or target another variant's process checks and uses.
bool foreign(const options& o, const std::string& key) {
    const std::string v = owning_variant(key);
    return o.child_of_all && !v.empty() && v != o.variant;
}

// Parameters from the config file and --set; the algorithm's are read (and checked) here, the
// variant's when its platform is elaborated. Unused keys are checked then, or here for golden.
// A child of --variant all declares another variant's keys as taken (strings it does not
// read), so that they are not unused here; their own variant's process checks them.
lnt_params load_params(const options& o, config::registry& reg) {
    if (!o.config_file.empty()) reg.load_file(o.config_file);
    for (const std::string& s : o.sets) reg.set_override(s);
    const std::vector<std::string> sims = simulated(o);
    for (const std::string& key : reg.given_keys()) {
        const std::string owner = owning_variant(key);
        if (foreign(o, key))
            reg.get_string(key, "", {}, "checked and used by " + owner + "'s own process");
        else if (!owner.empty() && !o.child_of_all &&
                 std::find(sims.begin(), sims.end(), owner) == sims.end())
            // Not a typo: a key of a variant this run does not elaborate, which would be
            // "unknown or unused" without saying why.
            throw config::error("parameter '" + key + "' is " + owner + "'s, and " +
                                (sims.empty() ? std::string("a golden run simulates no variant")
                                              : "this run simulates " + joined(sims) + " only") +
                                ": use --variant " + owner + " (or all), or leave it out");
    }
    const lnt_params p = read_params(config::scope(reg, "lnt"));
    if (simulated(o).empty()) reg.check_all_used();
    return p;
}

// The input stream: frames are read or generated when they are needed, never held.
std::unique_ptr<streams::frame_stream> open_input(const options& o, const lnt_params& p) {
    streams::stream_options so = o.stream;
    so.width = p.width;
    so.height = p.height;
    so.roi = {p.roi_row, p.roi_col, p.roi_rows_log2, p.roi_cols_log2, p.shift};
    // One line each, ours. A child of --variant all reads the input its parent reads and
    // warns about: it says nothing.
    if (!o.child_of_all)
        so.warn = [](const std::string& message) {
            if (isatty(STDERR_FILENO)) std::fputs("\r\033[K", stderr); // over a progress line
            std::fprintf(stderr, "lnt-sim: warning: %s\n", message.c_str());
        };
    return streams::open_stream(o.input, so);
}

std::string frame_name(int index) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d", index);
    return buf;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// "frame N" on stderr when it is a terminal; the stream's length is known only at its end.
class progress_line {
  public:
    explicit progress_line(std::string what)
        : what_(std::move(what)), tty_(isatty(STDERR_FILENO)) {}
    ~progress_line() {
        if (tty_ && shown_) std::fprintf(stderr, "\r\033[K");
    }
    void operator()(int done) {
        if (!tty_) return;
        shown_ = true;
        std::fprintf(stderr, "\r  %s: frame %d", what_.c_str(), done);
    }
    // Any other state, in place of the last.
    void show(const std::string& text) {
        if (!tty_) return;
        shown_ = true;
        std::fprintf(stderr, "\r\033[K  %s", text.c_str());
    }

  private:
    std::string what_;
    bool tty_, shown_ = false;
};

// One output directory, DIR/golden or DIR/VARIANT, filled as frames complete: masks/,
// overlay/ (--overlay) and frames.jsonl, a line a frame. It is built in a staging directory
// and moved into place by commit(): a run that fails before leaves nothing of it.
class frame_outputs {
  public:
    frame_outputs(const options& o, const std::string& name)
        : dir_(o.out, name), overlay_(o.overlay), jsonl_path_(dir_.path("frames.jsonl")) {
        dir_.make_subdir("masks");
        if (overlay_) dir_.make_subdir("overlay");
        jsonl_.open(jsonl_path_, std::ios::binary);
        if (!jsonl_) throw std::runtime_error(jsonl_path_ + ": cannot write");
    }
    // `image` is the input frame, which the overlay is drawn on.
    void add(int frame, const nlohmann::json& record, const mask_image& mask, int horizon,
             const rgb_image& image) {
        jsonl_ << record.dump() << "\n";
        report::write_mask_png(dir_.path("masks/" + frame_name(frame) + ".png"), mask);
        if (overlay_)
            report::write_rgb_png(dir_.path("overlay/" + frame_name(frame) + ".png"),
                                  report::overlay(image, mask, horizon));
    }
    // A file beside frames.jsonl, in the staging directory.
    std::string path(const std::string& name) const { return dir_.path(name); }
    void commit() {
        jsonl_.close();
        if (!jsonl_) throw std::runtime_error(jsonl_path_ + ": cannot write");
        dir_.commit();
    }

  private:
    report::staged_dir dir_;
    bool overlay_;
    std::string jsonl_path_;
    std::ofstream jsonl_;
};

// A frame's line in the terminal table: the few numbers of its golden result.
struct frame_line {
    int frame = 0;
    int horizon = 0;
    uint32_t hist_depth = 0;
    int kmeans_iters = 0;
    uint64_t navigable = 0, pixels = 0;
    lut_actions lut;
    report::frame_quality quality;
};

// Golden results scored against the float reference (and the ground truth where the stream
// has it), frame by frame; of each frame only its table line is kept.
class quality_log {
  public:
    explicit quality_log(const lnt_params& p) : reference_(p) {}

    // `f` is the frame golden processed as frame `index` of the stream.
    report::frame_quality add(int index, const frame_result& g, const streams::frame& f) {
        const float_result fr = reference_.process(f.image, f.roi_valid);
        report::frame_quality q;
        q.float_diff = mask_difference(g.mask, fr.mask);
        if (f.truth) {
            q.iou = mask_iou(g.mask, *f.truth);
            q.iou_float = mask_iou(fr.mask, *f.truth);
        }
        lines_.push_back({index, g.horizon, g.work.hist_depth, g.work.kmeans_iters, g.navigable,
                          g.mask.px.size(), g.work.lut, q});
        return q;
    }

    void print_table() const {
        std::printf("frame  horizon  depth  iters  navigable  add upd rep dis  float_diff  IoU\n");
        for (const frame_line& l : lines_)
            std::printf("%5d  %7d  %5u  %5d  %8.2f%%  %3d %3d %3d %3d  %9.3f%%  %s\n", l.frame,
                        l.horizon, l.hist_depth, l.kmeans_iters,
                        100.0 * double(l.navigable) / double(l.pixels), l.lut.additions,
                        l.lut.updates, l.lut.replacements, l.lut.discards,
                        100.0 * l.quality.float_diff,
                        l.quality.iou ? std::to_string(*l.quality.iou).substr(0, 6).c_str() : "-");
    }

    void print_summary() const {
        const nlohmann::json j = to_json();
        std::printf("  quality: integer and float masks differ on %.3f%% of pixels (mean)\n",
                    100.0 * j["float_diff_mean"].get<double>());
        if (j["iou_frames"].get<int>())
            std::printf("  IoU vs ground truth (%d frames): integer %.4f, float %.4f\n",
                        j["iou_frames"].get<int>(), j["iou_mean"].get<double>(),
                        j["iou_float_mean"].get<double>());
    }

    // summary.json's `golden`: the frames and the means over them.
    nlohmann::json to_json() const {
        double diff = 0, iou = 0, iou_float = 0;
        int with_truth = 0;
        for (const frame_line& l : lines_) {
            diff += l.quality.float_diff;
            if (l.quality.iou)
                iou += *l.quality.iou, iou_float += *l.quality.iou_float, ++with_truth;
        }
        nlohmann::json j = {
            {"frames", lines_.size()},
            {"float_diff_mean", diff / double(std::max<std::size_t>(lines_.size(), 1))},
            {"iou_frames", with_truth}};
        if (with_truth)
            j["iou_mean"] = iou / with_truth, j["iou_float_mean"] = iou_float / with_truth;
        return j;
    }

  private:
    float_model reference_;
    std::vector<frame_line> lines_;
};

// A variant's frames.jsonl record: what the variant's own units produced.
nlohmann::json variant_record(const testbench::variant_frame& v) {
    const variants::frame_timing& t = v.timing;
    uint64_t navigable = 0;
    for (uint8_t b : v.mask.px) navigable += b != 0;
    return {{"frame", v.frame},
            {"source", v.source},
            {"roi_valid", t.roi_valid},
            {"horizon", v.horizon},
            {"roi_mean", {t.roi_mean[0], t.roi_mean[1], t.roi_mean[2]}},
            {"roi_var", {t.roi_var[0], t.roi_var[1], t.roi_var[2]}},
            {"hist_depth", t.hist_depth},
            {"kmeans_iters", t.kmeans_iters},
            {"navigable", navigable},
            {"lut_actions", report::lut_actions_json(t.lut)},
            {"lut", report::lut_json(v.lut)},
            {"mask_hash", report::mask_hash(v.mask)},
            {"latency_cycles", t.mask_cycle - t.written_cycle}};
}

// What a run wrote in a variant's directory, for the output lines.
std::string variant_files(const options& o) {
    return std::string("masks/, frames.jsonl, stages.csv, frames.csv, components.csv") +
           (o.overlay ? ", overlay/" : "") + (o.trace ? ", trace.json" : "");
}

// summary.json's `run`: what was run. `parameters` are what the user set (not what a variant
// derives), as the registry has them and as `more` (the children's) adds; `parameter_values`
// every parameter's value in force, defaults included (and `more_values`, the children's), so
// that compare can say what a parameter one run did not set was in it.
nlohmann::json run_description(const options& o, const config::registry& reg,
                               const streams::frame_stream& stream, uint64_t frames_in,
                               const nlohmann::json& more = nlohmann::json::object(),
                               const nlohmann::json& more_values = nlohmann::json::object()) {
    nlohmann::json params = more, values = more_values;
    for (const config::param_info& i : reg.declared()) {
        values[i.key] = i.value_text;
        if (i.origin == "--set" ||
            (!o.config_file.empty() && i.origin.rfind(o.config_file + ":", 0) == 0))
            params[i.key] = i.value_text;
    }
    nlohmann::json variants = nlohmann::json::array();
    if (o.variant == "golden" || o.variant == "all") variants.push_back("golden");
    for (const std::string& v : simulated(o)) variants.push_back(v);
    return {{"command", o.command_line}, {"input", stream.description()}, {"frames", frames_in},
            {"variant", o.variant},      {"variants", variants},          {"parameters", params},
            {"parameter_values", values}};
}

// The end of every run: the frame table, what was run, the summary files and table, the
// outputs and each variant's checks against golden (`variant_stderr`: what goes to stderr
// after a variant's lines). Returns the exit code: the worst variant's (0, 3, 4).
int finish_run(const options& o, const nlohmann::json& summary, const quality_log& quality,
               double golden_s, const std::string& processes,
               const std::map<std::string, std::string>& variant_stderr) {
    const std::vector<const nlohmann::json*> vs = report::summary_variants(summary);
    quality.print_table();
    std::string dropped;
    for (const nlohmann::json* v : vs) {
        const std::size_t n = v->value("dropped_frames", nlohmann::json::array()).size();
        if (n)
            dropped += ", " + std::to_string(n) + " dropped by " +
                       (o.variant == "all" ? v->at("variant").get<std::string>() + "'s camera"
                                           : std::string("the camera"));
    }
    const nlohmann::json& run = summary["run"];
    const uint64_t frames_in = run["frames"].get<uint64_t>();
    std::printf("lnt-sim run: %s, %llu frame%s of %s%s; golden model %.2f s%s\n", o.variant.c_str(),
                static_cast<unsigned long long>(frames_in), frames_in == 1 ? "" : "s",
                run["input"].get<std::string>().c_str(), dropped.c_str(), golden_s,
                processes.c_str());
    quality.print_summary();
    report::write_text_atomic(o.out + "/summary.json", summary.dump(1) + "\n");
    report::write_text_atomic(o.out + "/summary.md", report::summary_markdown(summary));
    if (!vs.empty()) std::printf("\n%s", report::summary_table(summary).c_str());
    if (o.variant == "golden" || o.variant == "all")
        std::printf("  output: %s/golden (masks/, frames.jsonl%s)\n", o.out.c_str(),
                    o.overlay ? ", overlay/" : "");
    std::printf("  output: %s/summary.md, summary.json\n", o.out.c_str());
    for (const nlohmann::json* v : vs)
        std::printf("  output: %s/%s (%s)\n", o.out.c_str(),
                    v->at("variant").get<std::string>().c_str(), variant_files(o).c_str());
    int code = 0;
    for (const nlohmann::json* v : vs) {
        for (const std::string& f : report::fault_lines(*v, o.variant == "all" && vs.size() > 1))
            std::printf("  %s\n", f.c_str());
        std::printf("  %s\n", report::check_line(*v).c_str());
        std::fflush(stdout);
        const auto err = variant_stderr.find(v->at("variant").get<std::string>());
        if (err != variant_stderr.end()) std::fputs(err->second.c_str(), stderr);
        code = std::max(code, report::outcome_exit_code(*v));
    }
    return code;
}

// Golden on every frame of the stream: `add` takes each result; `between` runs after each
// frame (the children of --variant all are looked after there).
void run_golden(const lnt_params& p, streams::frame_stream& stream, uint64_t& frames_in,
                double& golden_s,
                const std::function<void(int, const frame_result&, const streams::frame&)>& add,
                const std::function<void()>& between) {
    progress_line progress("golden");
    golden_model model(p);
    for (streams::frame f;;) {
        cli::throw_if_interrupted();
        if (!stream.next(f)) break;
        ++frames_in;
        const auto start = std::chrono::steady_clock::now();
        const frame_result g = model.process(f.image, f.roi_valid);
        golden_s += seconds_since(start);
        add(f.index, g, f);
        progress(int(frames_in));
        if (between) between();
    }
}

// Golden's result `g` for frame `index` of the stream, the input `f`: scored by `quality`,
// written to `out` when there is one.
auto golden_writer(quality_log& quality, double& golden_s, std::optional<frame_outputs>& out) {
    return [&](int index, const frame_result& g, const streams::frame& f) {
        const auto start = std::chrono::steady_clock::now();
        const report::frame_quality q = quality.add(index, g, f);
        golden_s += seconds_since(start);
        if (!out) return;
        nlohmann::json record = report::frame_record(g, f.source, q);
        record["frame"] = index; // golden counts the frames it saw: the stream's index names it
        out->add(index, record, g.mask, g.horizon, f.image);
    };
}

// One process, golden or one simulated variant. With a variant, golden runs inside the
// variant's pass: the testbench's golden results, on exactly the frames the variant processed
// (the camera may drop some), are what the table shows, so golden is not computed twice. The
// stream is read once; each frame's outputs (its stages.csv and frames.csv rows included) are
// written when it completes; only its table line and its mask's cycle stay.
int run_one(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    const std::unique_ptr<streams::frame_stream> stream = open_input(o, p);
    const std::vector<std::string> sims = simulated(o);
    quality_log quality(p);
    double golden_s = 0; // the golden model and the float reference
    uint64_t frames_in = 0;
    std::optional<frame_outputs> golden_out;
    if (o.variant == "golden") golden_out.emplace(o, "golden");
    const auto add_golden = golden_writer(quality, golden_s, golden_out);

    std::optional<testbench::variant_run> simulated_run;
    std::optional<frame_outputs> variant_out;
    std::optional<testbench::report_files> variant_reports;
    if (sims.empty()) {
        run_golden(p, *stream, frames_in, golden_s, add_golden, {});
    } else {
        const std::string& v = sims.front();
        variant_out.emplace(o, v);
        variant_reports.emplace(variant_out->path("stages.csv"), variant_out->path("frames.csv"));
        // Frames between the stream and their completion, for the float reference, the ground
        // truth and the overlay: at most the camera's ring and the frame being captured. Frames
        // the camera dropped go as the testbench learns of them.
        std::map<int, streams::frame> held;
        // An input or output error inside the simulation is the run's own error: it must stop
        // the run as itself, not be classified as a fault the units detected.
        std::exception_ptr failure;
        auto guarded = [&failure](const auto& body) {
            try {
                return body();
            } catch (...) {
                failure = std::current_exception();
                throw;
            }
        };
        progress_line progress(v);
        testbench::run_options ro;
        ro.progress = std::ref(progress);
        for (const testbench::fault_spec& f : o.faults)
            if (!foreign(o, f.target)) ro.faults.push_back(f); // another variant's memory
        ro.keep_frames = false;
        ro.on_frame = [&](const testbench::variant_frame& vf, const frame_result& g) {
            guarded([&] {
                cli::throw_if_interrupted();
                held.erase(held.begin(), held.lower_bound(vf.frame));
                const auto it = held.find(vf.frame);
                if (it == held.end())
                    throw std::logic_error("frame " + std::to_string(vf.frame) +
                                           " completed but was never read from the stream");
                add_golden(vf.frame, g, it->second);
                variant_out->add(vf.frame, variant_record(vf), vf.mask, vf.horizon,
                                 it->second.image);
                held.erase(it);
            });
        };
        ro.on_dropped = [&](int n) { held.erase(n); };
        ro.keep_logs = false;
        ro.on_log = [&](const testbench::variant_run& run, const testbench::frame_log& log) {
            guarded([&] { variant_reports->add(run, log); });
        };
        const auto next = [&](streams::frame& f) {
            return guarded([&] {
                cli::throw_if_interrupted();
                if (!stream->next(f)) return false;
                held.emplace(f.index, f); // a copy: the testbench takes `f`
                return true;
            });
        };
        // Streamed as the simulation runs; unfinished (an error, a signal), it goes with the
        // staging directory.
        std::optional<models::trace::file> trace;
        if (o.trace) trace.emplace(variant_out->path("trace.json"), o.trace_level);
        testbench::variant_run r;
        try {
            const cli::simulation_interrupter stop_on_signal;
            r = testbench::run_variant(v, reg, p, next, ro);
        } catch (...) {
            if (failure) std::rethrow_exception(failure);
            cli::throw_if_interrupted(); // the simulation stopped for it
            throw;
        }
        if (failure) std::rethrow_exception(failure);
        cli::throw_if_interrupted(); // stopped with --inject: not an outcome to classify
        frames_in = r.frames_in;
        golden_s += r.golden_s;
        variant_reports->close();
        report::write_text_atomic(variant_out->path("components.csv"),
                                  testbench::components_csv(r));
        if (trace) trace->finish();
        simulated_run = std::move(r);
    }
    // The last point a signal stops the run: from here the outputs are moved into place and
    // the summaries written whatever comes (main then reports the signal).
    cli::throw_if_interrupted();
    if (golden_out) golden_out->commit();
    if (variant_out) variant_out->commit();
    if (!o.child_of_all)
        remove_stale_outputs(o.out, sims.empty() ? std::vector<std::string>{"golden"} : sims);

    // The summary always describes this run (a golden-only run has no timed variant), so an
    // older variant's summary never outlives the run that replaced the output.
    nlohmann::json summary = {{"variants", nlohmann::json::array()}};
    if (simulated_run) summary["variants"].push_back(variant_reports->summary(*simulated_run));
    summary["run"] = run_description(o, reg, *stream, frames_in);
    summary["golden"] = quality.to_json();
    std::map<std::string, std::string> mismatches;
    if (simulated_run)
        for (const std::string& m : simulated_run->mismatches)
            mismatches[simulated_run->variant] +=
                "lnt-sim: " + simulated_run->variant + " differs from golden at " + m + "\n";
    return finish_run(o, summary, quality, golden_s, "", mismatches);
}

// --variant all. SystemC elaborates once per process: golden runs here, each simulated
// variant in a child process (this binary, `run --variant V` with the same input, options,
// config and --set, `--out` in a staging directory), at most `jobs` at once; golden runs while
// they do. Each child reads the stream itself and writes its variant's outputs as a
// single-variant run does. At the end DIR/golden and each DIR/V are moved into place and one
// summary merges them. Any error, here or in a child, leaves DIR as it was.
int run_all(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    const std::unique_ptr<streams::frame_stream> stream = open_input(o, p);
    const std::vector<std::string>& sims = testbench::simulated_variants();
    // The children's output directories, never committed: removed whatever happens. Made
    // first, so that it removes the output directory last if this run created it.
    report::staged_dir work(o.out, "all");
    std::optional<frame_outputs> golden_out;
    golden_out.emplace(o, "golden");
    const int jobs = o.jobs ? o.jobs : cli::available_cpus();
    std::vector<cli::child_spec> specs;
    for (const std::string& v : sims) {
        cli::child_spec c{v, {o.argv0, "run"}, work.path(v + ".stdout"), work.path(v + ".stderr")};
        for (const std::string& a : child_arguments(o)) c.argv.push_back(a);
        for (const char* a : {"--variant", v.c_str(), "--out"}) c.argv.push_back(a);
        c.argv.push_back(work.path(v));
        c.argv.push_back("--child-of-all");
        specs.push_back(std::move(c));
    }
    // Declared after `work` and `golden_out`: an error kills and reaps the children before
    // their directories are removed.
    cli::child_pool children(std::move(specs), jobs, {0, 3, 4});
    children.poll(); // the first `jobs` start

    quality_log quality(p);
    double golden_s = 0;
    uint64_t frames_in = 0;
    run_golden(p, *stream, frames_in, golden_s, golden_writer(quality, golden_s, golden_out),
               [&] { children.poll(); });
    {
        progress_line waiting("");
        auto show = [&] {
            const std::vector<std::string> r = children.running();
            if (!r.empty()) waiting.show("waiting for " + joined(r));
        };
        show();
        children.wait(show);
    }

    // Each child's summary: its variant's object, the parameters it used, what it said on
    // stderr (the frames that differ from golden).
    std::vector<nlohmann::json> objects;
    nlohmann::json params = nlohmann::json::object(), values = nlohmann::json::object();
    std::map<std::string, std::string> child_stderr;
    for (std::size_t i = 0; i < sims.size(); ++i) {
        const std::string& v = sims[i];
        const std::string file = work.path(v + "/summary.json");
        nlohmann::json s;
        try {
            s = nlohmann::json::parse(read_text(file));
        } catch (const std::exception& e) {
            throw std::runtime_error(v + "'s process left no readable summary (" + file + ": " +
                                     e.what() + ")");
        }
        const std::vector<const nlohmann::json*> vs = report::summary_variants(s);
        if (vs.size() != 1 || vs[0]->value("variant", std::string()) != v)
            throw std::runtime_error(file + ": not the summary of " + v + " alone");
        if (s["run"]["frames"] != frames_in)
            throw std::runtime_error(v + "'s process read " + s["run"]["frames"].dump() +
                                     " frames of the input, this one " + std::to_string(frames_in));
        objects.push_back(*vs[0]);
        for (const auto& [k, val] : s["run"]["parameters"].items())
            if (owning_variant(k).empty() || owning_variant(k) == v) params[k] = val;
        const nlohmann::json child_values =
            s["run"].value("parameter_values", nlohmann::json::object());
        for (const auto& [k, val] : child_values.items())
            if (owning_variant(k).empty() || owning_variant(k) == v) values[k] = val;
        child_stderr[v] = read_text(children.specs()[i].stderr_path);
    }
    cli::throw_if_interrupted(); // the last point a signal stops the run (as run_one)
    golden_out->commit();
    for (const std::string& v : sims)
        report::move_into_place(work.path(v + "/" + v), o.out + "/" + v);
    remove_stale_outputs(o.out, known_variants());

    nlohmann::json summary = {{"variants", report::merge_variants(objects)}};
    summary["run"] = run_description(o, reg, *stream, frames_in, params, values);
    summary["golden"] = quality.to_json();
    std::string processes;
    if (!sims.empty())
        processes =
            "; " + joined(sims) +
            (sims.size() == 1
                 ? " in its own process"
                 : " each in its own process, " +
                       std::to_string(std::min<std::size_t>(std::size_t(jobs), sims.size())) +
                       " at a time");
    return finish_run(o, summary, quality, golden_s, processes, child_stderr);
}

int run(const options& o) {
    if (!o.child_of_all) check_output_dir(o.out); // a child's is its parent's staging
    return o.variant == "all" ? run_all(o) : run_one(o);
}

// Peak resident memory of this process, in MB.
double peak_rss_mb() {
    struct rusage u {};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

// Frames are read or generated when the model needs them (memory stays flat over any stream);
// the whole run and the model alone are timed apart.
int bench(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    const auto total_start = std::chrono::steady_clock::now();
    const std::unique_ptr<streams::frame_stream> stream = open_input(o, p);
    double input_s = 0;
    auto next = [&](streams::frame& f) {
        cli::throw_if_interrupted();
        const auto t = std::chrono::steady_clock::now();
        const bool more = stream->next(f);
        input_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        return more;
    };
    uint64_t frames = 0, dropped = 0;
    double model_s = 0, check_s = 0;
    uint64_t navigable = 0; // printed, so the work cannot be optimised away
    if (o.variant == "golden") {
        golden_model model(p);
        for (streams::frame f; next(f); ++frames) {
            const auto t = std::chrono::steady_clock::now();
            navigable += model.process(f.image, f.roi_valid).navigable;
            model_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
        }
    } else {
        testbench::run_options ro;
        ro.keep_frames = false;
        ro.keep_logs = false;
        ro.on_frame = [&](const testbench::variant_frame& v, const frame_result&) {
            for (uint8_t b : v.mask.px) navigable += b != 0;
        };
        testbench::variant_run r;
        try {
            const cli::simulation_interrupter stop_on_signal;
            r = testbench::run_variant(o.variant, reg, p, next, ro);
        } catch (...) {
            cli::throw_if_interrupted(); // the simulation stopped for it, or `next` threw it
            throw;
        }
        cli::throw_if_interrupted();
        if (!r.mismatches.empty())
            throw std::runtime_error(o.variant + " differs from golden at " + r.mismatches.front());
        frames = r.frames_in - r.dropped.size();
        dropped = r.dropped.size();
        check_s = r.check_s;
        model_s = r.wall_s - r.check_s;
    }
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - total_start).count();
    std::printf(
        "{\"variant\":\"%s\",\"frames\":%llu,\"dropped\":%llu,"
        "\"total_s\":%.6f,\"total_fps\":%.2f,\"model_s\":%.6f,\"model_fps\":%.2f,"
        "\"input_s\":%.6f,\"check_s\":%.6f,\"peak_rss_mb\":%.1f,\"navigable_total\":%llu}\n",
        o.variant.c_str(), static_cast<unsigned long long>(frames),
        static_cast<unsigned long long>(dropped), total_s,
        total_s > 0 ? double(frames) / total_s : 0.0, model_s,
        model_s > 0 ? double(frames) / model_s : 0.0, input_s, check_s, peak_rss_mb(),
        static_cast<unsigned long long>(navigable));
    return 0;
}

// A directory of its own under the system's temporary directory, removed with everything in
// it when destroyed.
class scratch_dir {
  public:
    scratch_dir() {
        std::string t = (std::filesystem::temp_directory_path() / "lnt-sim-XXXXXX").string();
        if (!mkdtemp(t.data())) throw std::runtime_error(t + ": cannot create");
        path_ = t;
    }
    ~scratch_dir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    scratch_dir(const scratch_dir&) = delete;
    scratch_dir& operator=(const scratch_dir&) = delete;
    std::string path(const std::string& name) const { return path_ + "/" + name; }

  private:
    std::string path_;
};

// Each simulated variant is elaborated to declare its parameters; with --variant all, each in
// a process of its own (SystemC elaborates once per process), and their lists merged: this
// process's (the algorithm's), then each variant's lines not listed yet.
int params(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    const std::vector<std::string> sims = simulated(o);
    if (o.variant != "all" || sims.empty()) {
        for (const std::string& v : sims) testbench::declare_parameters(v, reg, p);
        std::fputs(reg.describe().c_str(), stdout);
        return 0;
    }
    const scratch_dir tmp;
    std::vector<cli::child_spec> specs;
    for (const std::string& v : sims) {
        cli::child_spec c{v, {o.argv0, "params"}, tmp.path(v + ".stdout"), tmp.path(v + ".stderr")};
        for (const std::string& a : child_arguments(o)) c.argv.push_back(a);
        for (const char* a : {"--variant", v.c_str(), "--child-of-all"}) c.argv.push_back(a);
        specs.push_back(std::move(c));
    }
    cli::child_pool children(std::move(specs), cli::available_cpus(), {0});
    children.wait();
    std::string out = reg.describe();
    std::set<std::string> listed;
    for (const std::string& line : lines(out)) listed.insert(line);
    for (std::size_t i = 0; i < sims.size(); ++i)
        for (const std::string& line : lines(read_text(children.specs()[i].stdout_path))) {
            const std::string key = line.substr(0, line.find(" = "));
            const std::string owner = owning_variant(key);
            if (!owner.empty() && owner != sims[i]) continue; // another's, only taken there
            if (listed.insert(line).second) out += line + "\n";
        }
    std::fputs(out.c_str(), stdout);
    return 0;
}

// The variant's address map (region, base, size, crossbar slave) and the memories and
// mailboxes faults can name.
int map(const options& o) {
    config::registry reg;
    const lnt_params p = load_params(o, reg);
    std::vector<testbench::fault_target> targets;
    const variants::address_map m = testbench::declare_parameters(o.variant, reg, p, &targets);
    std::printf("address map of %s (region, base, size, crossbar slave port):\n",
                o.variant.c_str());
    for (const variants::region& r : m.regions())
        std::printf("  %-18s 0x%08llx  %10llu  s%u\n", r.name.c_str(),
                    static_cast<unsigned long long>(r.base),
                    static_cast<unsigned long long>(r.size), r.slave);
    std::printf("memories with their sizes, mailboxes and FSL links (flip:MEMORY:BYTE:..., "
                "mailbox:NAME@N, fsl:LINK[:BIT]@N):\n");
    for (const testbench::fault_target& t : targets)
        if (t.bytes)
            std::printf("  %s  %llu bytes\n", t.name.c_str(),
                        static_cast<unsigned long long>(t.bytes));
        else
            std::printf("  %s\n", t.name.c_str());
    return 0;
}

int compare(const options& o) {
    const report::comparison c = report::compare_summaries(
        report::read_summary(o.positional[0]), report::read_summary(o.positional[1]), o.tolerance);
    std::fputs(c.notes.c_str(), stdout);
    std::fputs(c.table.c_str(), stdout);
    std::printf("%d stage%s beyond the %.3f%% tolerance, %d present in one run only\n", c.beyond,
                c.beyond == 1 ? "" : "s", o.tolerance, c.missing);
    return c.beyond || c.missing ? 1 : 0;
}

} // namespace

// libsystemc's own main() calls sc_main; lnt-sim has its own main (below) so that it controls
// the environment before SystemC starts, and this definition only satisfies the link.
int sc_main(int, char**) {
    return 0;
}

namespace {

int dispatch(const options& o) {
    if (o.help_for == "sweep") {
        std::fputs(sweep::help_text, stdout);
        return 0;
    }
    if (!o.help_for.empty()) {
        options unused;
        std::fputs(command_app(o.help_for, unused)->help().c_str(), stdout);
        return 0;
    }
    if (o.command == "--version") {
        std::printf("lnt-sim %s\n", LNT_SIM_VERSION);
        return 0;
    }
    if (o.command == "run") return run(o);
    if (o.command == "bench") return bench(o);
    if (o.command == "params") return params(o);
    if (o.command == "compare") return compare(o);
    if (o.command == "map") return map(o);
    std::fputs(usage().c_str(), stdout);
    return 0;
}

// The one line SIGINT or SIGTERM ends with, and the exit code (128 + the signal). A run says
// whether it wrote its outputs: a signal before the last check leaves DIR as it was; one
// after it comes while the outputs are moved into place, which completes.
int interrupted_exit(int sig, const std::string& command, const std::string& out, bool done) {
    std::string what;
    if (command == "run") what = done ? " after " + out + " was written" : "; nothing written";
    std::fflush(stdout);
    std::fprintf(stderr, "lnt-sim: interrupted (%s)%s\n", cli::signal_name(sig).c_str(),
                 what.c_str());
    return 128 + sig;
}

} // namespace

int main(int argc, char** argv) {
    setenv("SC_COPYRIGHT_MESSAGE", "DISABLE", 1); // keep stdout to results (bench: one JSON line)
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT); // our errors say it
    std::string command, out;
    int code = 0;
    try {
        cli::install_interrupt_handlers();
        if (argc > 1 && std::string(argv[1]) == "sweep") // its own options and errors
            return sweep::sweep_command({argv + 2, argv + argc});
        const options o = parse(argc, argv);
        command = o.command;
        out = o.out;
        code = dispatch(o);
    } catch (const usage_error& e) {
        std::fprintf(stderr, "lnt-sim: error: %s\n%s", e.what(), usage().c_str());
        return 2;
    } catch (const std::exception& e) {
        // Whatever an interrupted run threw (`interrupted`, or a simulation that sc_stop
        // ended early) is the signal's doing.
        if (const int sig = cli::interrupt_signal())
            return interrupted_exit(sig, command, out, false);
        std::string msg = e.what();
        std::replace(msg.begin(), msg.end(), '\n', ' '); // SystemC reports span lines
        std::fprintf(stderr, "lnt-sim: error: %s\n", msg.c_str());
        return 1;
    }
    if (const int sig = cli::interrupt_signal()) return interrupted_exit(sig, command, out, true);
    return code;
}
