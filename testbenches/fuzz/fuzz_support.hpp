// What every harness shares: the input as a file (the parsers a user feeds read files), and the
// rule that the only acceptable failure is the parser's documented error with a message.
//
// A harness is `LLVMFuzzerTestOneInput`; built with -DLNT_FUZZ=ON it links libFuzzer's main,
// in the normal build `replay_main.cpp`'s, which runs it on every file of the committed corpus.
// Anything but the documented error (another exception type, an empty message, a crash, a
// sanitizer report, a broken invariant) aborts: a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace lnt::fuzz {

// Stops the process with a message: libFuzzer (or the replay) records the input as a finding.
[[noreturn]] inline void finding(const std::string& what) {
    std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

inline void check(bool ok, const std::string& what) {
    if (!ok) finding(what);
}

// A directory of this process's own under the system's temporary directory, removed at exit.
class scratch_dir {
  public:
    scratch_dir()
        : path_(std::filesystem::temp_directory_path() /
                ("lnt-fuzz-" + std::to_string(::getpid()))) {
        std::filesystem::create_directories(path_);
    }
    ~scratch_dir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }

  private:
    std::filesystem::path path_;
};

// Writes the input to NAME in the scratch directory (overwriting the last one) and returns its
// path.
inline std::string write_input(const uint8_t* data, std::size_t size, const std::string& name) {
    static scratch_dir dir;
    const std::filesystem::path p = dir.path() / name;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    out.close();
    if (!out) finding("cannot write the input to " + p.string());
    return p.string();
}

// Runs `f`: true when it returns, false when it throws the documented error E with a message
// (that names `must_name`, when given: the file the user gave). Any other exception, or E
// without a message, is a finding.
template <class E, class F>
bool expect_only(F&& f, const std::string& must_name = "") {
    try {
        f();
        return true;
    } catch (const E& e) {
        const std::string msg = e.what();
        check(!msg.empty(), "an error with an empty message");
        check(must_name.empty() || msg.find(must_name) != std::string::npos,
              "an error that does not name '" + must_name + "': " + msg);
        return false;
    } catch (const std::exception& e) {
        finding(std::string("unexpected exception: ") + e.what());
    } catch (...) {
        finding("unexpected exception of a non-standard type");
    }
}

inline std::string as_string(const uint8_t* data, std::size_t size) {
    return std::string(reinterpret_cast<const char*>(data), size);
}

} // namespace lnt::fuzz
