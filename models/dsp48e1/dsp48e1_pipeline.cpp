#include "models/dsp48e1/dsp48e1_pipeline.hpp"

#include <stdexcept>

namespace lnt::models::dsp48e1 {

attributes registers_from(const config::scope& s, attributes base) {
    // Defaults give the 3-cycle latency of timing-facts.md (DSP48E1, "latency from registers":
    // 3 = AREG=BREG=1 + MREG + PREG).
    const auto reg = [&](const char* name, unsigned def, unsigned hi, const char* what) {
        return static_cast<unsigned>(s.get_int(
            name, def, 0, hi,
            std::string(what) + " pipeline registers (UG369; timing-facts.md DSP48E1 \"latency "
                                "from registers\", default 3 = AREG=BREG=1 + MREG + PREG)"));
    };
    base.areg = reg("areg", base.areg, 2, "AREG: A input");
    base.breg = reg("breg", base.breg, 2, "BREG: B input");
    base.creg = reg("creg", base.creg, 1, "CREG: C input");
    base.dreg = reg("dreg", base.dreg, 1, "DREG: D input");
    base.adreg = reg("adreg", base.adreg, 1, "ADREG: pre-adder output");
    base.mreg = reg("mreg", base.mreg, 1, "MREG: multiplier output");
    base.preg = reg("preg", base.preg, 1, "PREG: P output");
    base.validate();
    return base;
}

pipeline::pipeline(const attributes& attr) : slice_(attr), latency_(attr.latency()) {}

std::optional<outputs> pipeline::issue(const inputs& in) {
    if (issued_)
        throw std::logic_error("DSP48E1 pipeline: two operations issued in one cycle (II = 1)");
    issued_ = true;
    ++stats_.ops;
    const outputs out = slice_.eval(in);
    if (latency_ == 0) return out;
    flight_.push_back({stats_.cycles + latency_, out});
    return std::nullopt;
}

std::optional<outputs> pipeline::clock() {
    if (issued_ || !flight_.empty()) ++stats_.busy_cycles;
    issued_ = false;
    ++stats_.cycles;
    if (!flight_.empty() && flight_.front().due == stats_.cycles) {
        const outputs out = flight_.front().out;
        flight_.pop_front();
        return out;
    }
    return std::nullopt;
}

} // namespace lnt::models::dsp48e1
