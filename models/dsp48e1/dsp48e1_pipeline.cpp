#include "models/dsp48e1/dsp48e1_pipeline.hpp"

#include <stdexcept>
#include <string>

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
    base.acascreg = reg("acascreg", base.acascreg, 2, "ACASCREG: A registers before ACOUT");
    base.bcascreg = reg("bcascreg", base.bcascreg, 2, "BCASCREG: B registers before BCOUT");
    base.creg = reg("creg", base.creg, 1, "CREG: C input");
    base.dreg = reg("dreg", base.dreg, 1, "DREG: D input");
    base.adreg = reg("adreg", base.adreg, 1, "ADREG: pre-adder output");
    base.mreg = reg("mreg", base.mreg, 1, "MREG: multiplier output");
    base.preg = reg("preg", base.preg, 1, "PREG: P output");
    base.inmodereg = reg("inmodereg", base.inmodereg, 1, "INMODEREG: INMODE control");
    base.opmodereg = reg("opmodereg", base.opmodereg, 1, "OPMODEREG: OPMODE control");
    base.alumodereg = reg("alumodereg", base.alumodereg, 1, "ALUMODEREG: ALUMODE control");
    base.carryinreg = reg("carryinreg", base.carryinreg, 1, "CARRYINREG: CARRYIN");
    base.carryinselreg =
        reg("carryinselreg", base.carryinselreg, 1, "CARRYINSELREG: CARRYINSEL control");
    base.validate();
    return base;
}

pipeline::pipeline(const attributes& attr)
    : slice_(attr), latency_(attr.latency()), pending_(latency_ + 1) {
    slice_.ce.p = false;
}

const char* pipeline::name(field f) {
    static const char* const names[] = {"A",       "B",           "C",         "D",
                                        "PCIN",    "ACIN",        "BCIN",      "OPMODE",
                                        "ALUMODE", "INMODE",      "INMODE[4]", "CARRYINSEL",
                                        "CARRYIN", "CARRYCASCIN", "MULTSIGNIN"};
    return names[static_cast<unsigned>(f)];
}

void pipeline::apply(const write& w) {
    inputs& in = slice_.in;
    const auto u32 = static_cast<uint32_t>(w.value);
    const auto u8 = static_cast<uint8_t>(w.value);
    switch (w.f) {
    case field::a:
        in.a = u32;
        break;
    case field::b:
        in.b = u32;
        break;
    case field::c:
        in.c = w.value;
        break;
    case field::d:
        in.d = u32;
        break;
    case field::pcin:
        in.pcin = w.value;
        break;
    case field::acin:
        in.acin = u32;
        break;
    case field::bcin:
        in.bcin = u32;
        break;
    case field::opmode:
        in.opmode = u8;
        break;
    case field::alumode:
        in.alumode = u8;
        break;
    case field::inmode_pre:
        in.inmode = static_cast<uint8_t>((in.inmode & inmode::b1) | (u8 & ~inmode::b1));
        break;
    case field::inmode_b:
        in.inmode = static_cast<uint8_t>((in.inmode & ~inmode::b1) | (u8 & inmode::b1));
        break;
    case field::carryinsel:
        in.carryinsel = u8;
        break;
    case field::carryin:
        in.carryin = w.value != 0;
        break;
    case field::carrycascin:
        in.carrycascin = w.value != 0;
        break;
    case field::multsignin:
        in.multsignin = w.value != 0;
        break;
    }
}

std::optional<outputs> pipeline::issue(const inputs& op) {
    if (issued_)
        throw std::logic_error("DSP48E1 pipeline: two operations issued in one cycle (II = 1)");
    const attributes& at = slice_.attr();
    const unsigned xs = op.opmode & 3, ys = (op.opmode >> 2) & 3, zs = (op.opmode >> 4) & 7;
    const uint8_t cis = op.carryinsel;
    const bool a_casc = at.a_input == input_source::cascade;
    const bool b_casc = at.b_input == input_source::cascade;
    const field fa = a_casc ? field::acin : field::a, fb = b_casc ? field::bcin : field::b;
    const uint64_t va = a_casc ? op.acin : op.a, vb = b_casc ? op.bcin : op.b;

    // Only the inputs the operation uses are written; the others keep what they hold.
    std::vector<write> plan;
    const auto need = [&](field f, path p, uint64_t value) {
        plan.push_back({f, value, latency_ - at.latency(p)});
    };
    if (xs == 3) {
        need(fa, path::a_concat, va);
        need(fb, path::b_concat, vb);
    }
    if (xs == 1 || cis == carryinsel::round_ab) { // the multiplier's inputs
        if (!(op.inmode & inmode::a_zero))
            need(fa, (op.inmode & inmode::a1) ? path::a1_mult : path::a_mult, va);
        need(fb, (op.inmode & inmode::b1) ? path::b1_mult : path::b_mult, vb);
        if (at.use_dport && (op.inmode & inmode::d_en)) need(field::d, path::d, op.d);
        need(field::inmode_pre, path::inmode, op.inmode);
        need(field::inmode_b, path::inmode_b, op.inmode);
    }
    const bool pattern_c =
        at.use_pattern_detect && (at.sel_pattern_c || at.sel_mask != mask_source::mask);
    if (ys == 3 || zs == 3 || pattern_c) need(field::c, path::c, op.c);
    if (zs == 1 || zs == 5 || cis == carryinsel::not_pcin47 || cis == carryinsel::pcin47)
        need(field::pcin, path::cascade, op.pcin);
    if (cis == carryinsel::carrycascin) need(field::carrycascin, path::cascade, op.carrycascin);
    if (zs == 4) need(field::multsignin, path::cascade, op.multsignin);
    need(field::opmode, path::opmode, op.opmode);
    need(field::alumode, path::alumode, op.alumode);
    need(field::carryinsel, path::carryinsel, op.carryinsel);
    if (cis == carryinsel::carryin) need(field::carryin, path::carryin, op.carryin);

    const auto bucket = [&](const write& w) -> std::vector<write>& {
        return pending_[(stats_.cycles + w.offset) % pending_.size()];
    };
    for (const write& w : plan)
        for (const write& held : bucket(w))
            if (held.f == w.f && held.value != w.value)
                throw std::logic_error("DSP48E1 pipeline: two operations need port " +
                                       std::string(name(w.f)) + " in cycle " +
                                       std::to_string(stats_.cycles + w.offset) +
                                       " with different values");
    issued_ = true;
    ++stats_.ops;
    for (const write& w : plan) {
        std::vector<write>& b = bucket(w);
        bool held = false;
        for (const write& x : b) held = held || x.f == w.f;
        if (held) continue;
        b.push_back(w);
        if (w.offset == 0) apply(w);
    }
    if (latency_ == 0) return slice_.out();
    due_.push_back(stats_.cycles + latency_);
    slice_.ce.p = due_.front() == stats_.cycles + 1;
    return std::nullopt;
}

std::optional<outputs> pipeline::clock() {
    if (issued_ || !due_.empty()) ++stats_.busy_cycles;
    issued_ = false;
    slice_.clock();
    pending_[stats_.cycles % pending_.size()].clear();
    ++stats_.cycles;
    for (const write& w : pending_[stats_.cycles % pending_.size()]) apply(w);
    std::optional<outputs> result;
    if (!due_.empty() && due_.front() == stats_.cycles) {
        due_.pop_front();
        result = slice_.out();
    }
    slice_.ce.p = !due_.empty() && due_.front() == stats_.cycles + 1;
    return result;
}

} // namespace lnt::models::dsp48e1
