#include "sweep/cache.hpp"

#include "report/report.hpp"
#include "streams/streams.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#ifndef LNT_SIM_VERSION
#error "LNT_SIM_VERSION: the project's version, defined by src/CMakeLists.txt"
#endif

namespace fs = std::filesystem;

namespace lnt::sweep {
namespace {

// Size and hash of a file's bytes, read in blocks (a video may be large).
std::string file_identity(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot read");
    uint64_t h = fnv1a_basis;
    uint64_t size = 0;
    std::vector<char> block(1 << 16);
    while (in) {
        in.read(block.data(), std::streamsize(block.size()));
        const std::size_t n = std::size_t(in.gcount());
        h = fnv1a(block.data(), n, h);
        size += n;
    }
    return std::to_string(size) + ":" + hex(h);
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

} // namespace

std::string hex(uint64_t h) {
    char buf[17];
    for (int i = 15; i >= 0; --i, h >>= 4) buf[i] = "0123456789abcdef"[h & 15];
    buf[16] = 0;
    return buf;
}

std::string input_identity(const std::string& source) {
    // One spelling a stream ("synthetic", "synthetic:1": the same); the stream checks the
    // depth against the run's ROI.
    if (streams::is_synthetic_source(source))
        return streams::synthetic_source_name(streams::parse_synthetic_source(source));
    std::error_code ec;
    if (fs::is_directory(source, ec)) {
        std::vector<std::string> names;
        for (const fs::directory_entry& e : fs::directory_iterator(source))
            if (e.is_regular_file()) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        std::string id = "directory";
        for (const std::string& n : names)
            id += " " + n + ":" + file_identity((fs::path(source) / n).string());
        return id;
    }
    if (fs::is_regular_file(source, ec)) return "file " + file_identity(source);
    throw std::runtime_error("--input " + source +
                             ": no such file or directory (nor synthetic[:SEED])");
}

std::string binary_version() {
    return std::string(LNT_SIM_VERSION) + " " + file_identity("/proc/self/exe");
}

std::string canonical(const nlohmann::json& description) {
    return description.dump();
}

result_cache::result_cache(std::string dir) : dir_(std::move(dir)) {
    fs::create_directories(dir_);
}

std::string result_cache::path(const std::string& kind, const std::string& key) const {
    return dir_ + "/" + kind + "-" + hex(stable_hash(key)) + ".json";
}

std::optional<nlohmann::json> result_cache::find(const std::string& kind,
                                                 const std::string& key) const {
    const std::string file = path(kind, key);
    std::error_code ec;
    if (!fs::exists(file, ec)) return std::nullopt;
    // Written by rename, so never half a file; one that does not parse or holds another
    // description is not this point's result.
    const nlohmann::json j = nlohmann::json::parse(read_text(file), nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.value("key", std::string()) != key ||
        !j.contains("value"))
        return std::nullopt;
    return j["value"];
}

void result_cache::store(const std::string& kind, const std::string& key,
                         const nlohmann::json& value) const {
    report::write_text_atomic(path(kind, key),
                              nlohmann::json{{"key", key}, {"value", value}}.dump(1) + "\n");
}

} // namespace lnt::sweep
