// FNV-1a, 64 bits, over bytes: the one hash of the project's outputs and caches (mask hashes in
// summaries, the sweep's cache keys, the tests' run digests). Stable across runs, machines and
// builds, as std::hash is not. A pointer loop: the sweep hashes its own 40 MB binary, in code
// that is unoptimised under ASan.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lnt {

constexpr uint64_t fnv1a_basis = 0xcbf29ce484222325ull;

inline uint64_t fnv1a(const void* data, std::size_t n, uint64_t h = fnv1a_basis) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (const unsigned char* end = p + n; p != end; ++p) h = (h ^ *p) * 0x100000001b3ull;
    return h;
}

} // namespace lnt
