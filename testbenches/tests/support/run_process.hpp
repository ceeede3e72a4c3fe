// Running a program as a user would (a shell command line, its output captured to files) and
// reading what it wrote: the helpers of the tests that drive the lnt-sim binary.
#pragma once

#include "support/temp_dir.hpp"

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

namespace lnt::test {

inline std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

inline std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

inline std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

struct command_result {
    int code = -1; // the exit code, or 128 + the signal that ended it
    std::string out, err;
};

inline std::string describe(const command_result& r) {
    return "exit " + std::to_string(r.code) + "\n--- stdout:\n" + r.out + "--- stderr:\n" + r.err;
}

// `program args...` with no input, `env` (assignments such as "A=1 B=2") in its environment,
// in directory `cwd` (the test's own when empty).
inline command_result run_command(const std::string& program, const std::vector<std::string>& args,
                                  const std::string& env = "", const std::string& cwd = "") {
    const temp_dir io("lnt_run");
    std::string cmd = cwd.empty() ? "" : "cd " + shell_quote(cwd) + " && ";
    cmd += env.empty() ? "" : env + " ";
    cmd += shell_quote(program);
    for (const std::string& a : args) cmd += " " + shell_quote(a);
    cmd += " >" + shell_quote(io / "out") + " 2>" + shell_quote(io / "err") + " </dev/null";
    const int status = std::system(cmd.c_str());
    command_result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_file(io / "out");
    r.err = read_file(io / "err");
    return r;
}

} // namespace lnt::test
