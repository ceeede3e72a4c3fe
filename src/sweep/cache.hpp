// The sweep's cache: a point's result stored under the hash of its canonical description
// (variant, every effective parameter, input identity, frame count, lnt-sim version), one
// file a point, written whole or not at all, so that a rerun, or a sweep resumed after being
// killed, finds every point that finished and only those.
#pragma once

#include "lnt/fnv1a.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace lnt::sweep {

// FNV-1a of a string (lnt/fnv1a.hpp).
inline uint64_t stable_hash(const std::string& bytes, uint64_t h = fnv1a_basis) {
    return fnv1a(bytes.data(), bytes.size(), h);
}
std::string hex(uint64_t h);

// What identifies an input: a synthetic stream its seed; a file its size and contents; a
// directory each regular file's name, size and contents, in name order.
std::string input_identity(const std::string& source);

// This binary: the project version and a hash of the executable's bytes, so that a rebuild
// whose model differs never reuses a result of the old one.
std::string binary_version();

// The canonical description of a point: a JSON object whose keys sort (nlohmann::json's
// objects are ordered maps), dumped without spaces.
std::string canonical(const nlohmann::json& description);

// Files DIR/cache/<kind>-<hash>.json holding {"key": canonical description, "value": ...}.
// A lookup compares the stored key with the wanted one, so two descriptions with the same hash
// never share a result.
class result_cache {
  public:
    explicit result_cache(std::string dir);
    std::optional<nlohmann::json> find(const std::string& kind, const std::string& key) const;
    void store(const std::string& kind, const std::string& key, const nlohmann::json& value) const;
    std::string path(const std::string& kind, const std::string& key) const;

  private:
    std::string dir_;
};

} // namespace lnt::sweep
