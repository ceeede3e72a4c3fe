#include "variants/common/pu0_rgbfil.hpp"

#include "variants/common/fused_loop.hpp"

namespace lnt::variants {

namespace {
// Estimates (mb-gcc -O2 as it would compile the loops below, not measured). The five row
// pointers and the column offset stay in registers; the tap loop is unrolled.
// A tap word: lbui x4 (byte k of channel c at row[t] + 3 * (4g + k) + c, immediate offsets),
// bslli x3 (<< 8, 16, 24), or x3; then put.
constexpr op_mix pack_word{3, 4, 0, 0, 3, 0, 0, 0};
// A group pair (two groups, ten words): addik (column offset += 24), cmp, bltid back.
constexpr op_mix group_pair{2, 0, 0, 0, 0, 0, 1, 0};
// A result word (four filtered bytes): get, then bsrli x3 and sbi x4 (the stores go through
// the decimated row's view).
constexpr op_mix unpack_word{0, 0, 0, 0, 3, 0, 0, 0};
// A channel: imm + cput of the command, loop setup (five pointers, offset).
constexpr op_mix channel_setup{7, 0, 0, 0, 0, 0, 0, 0};

// The tap word of group `g` of tap row `t` of a channel: its four columns' bytes.
uint32_t tap_word(const uint8_t* row, int g) {
    uint32_t word = 0;
    for (int k = 0; k < 4; ++k) word |= uint32_t{row[3 * (4 * g + k)]} << (8 * k);
    return word;
}
} // namespace

void pu0_rgbfil_compute::decimate_row(pu_ctx& ctx, const local_view<uint8_t> (&rows)[5], int width,
                                      local_view<uint16_t>, local_view<uint8_t> out) {
    using models::coproc::command_word;
    using models::coproc::rgbfil;
    for (unsigned c = 0; c < 3; ++c) {
        // The tap rows' bytes of this channel, their range checked once (the last byte each
        // row is read at) rather than on every byte.
        taps tap;
        for (unsigned t = 0; t < rgbfil::taps; ++t) {
            rows[t].at(std::size_t(3 * (width - 1)) + c);
            tap[t] = rows[t].at(c);
        }
        ctx.charge(channel_setup);
        ctx.put(port[c], command_word(rgbfil::op_filter_row, uint32_t(width)), true);
        rgbfil* unit = units_[c];
        if (fused_ && unit && unit->from_pu().takes_direct()) {
            filter_fused(ctx, *unit, tap, width, c, out);
            ++fused_channels_;
        } else {
            filter_hal(ctx, tap, width, c, out);
        }
    }
}

void pu0_rgbfil_compute::filter_hal(pu_ctx& ctx, const taps& tap, int width, unsigned c,
                                    const local_view<uint8_t>& out) {
    using models::coproc::rgbfil;
    words_.resize(2 * rgbfil::taps);
    int results = 0;
    const auto get_result = [&] {
        const models::fsl_word w = ctx.get(port[c]);
        ctx.charge(unpack_word);
        for (int k = 0; k < 4; ++k)
            out.store(std::size_t(3 * (4 * results + k) + int(c)), uint8_t(w.data >> (8 * k)));
        ++results;
    };
    // Two groups a burst. The word of outputs 4h..4h+3 is computed after group 2h + 2
    // (rgbfil.hpp); the PU gets it one burst later, when it is surely there, so it does not
    // wait for the co-processor's pipeline, and the co-processor holds at most two.
    for (int g = 0; g < width / 4; g += 2) {
        std::size_t n = 0;
        for (int gg = g; gg < g + 2; ++gg)
            for (unsigned t = 0; t < rgbfil::taps; ++t) words_[n++] = tap_word(tap[t], gg);
        ctx.put_stream(port[c], words_.data(), n, pack_word);
        ctx.charge(group_pair);
        if (g >= 4) get_result();
    }
    while (results < width / 8) get_result();
}

void pu0_rgbfil_compute::filter_fused(pu_ctx& ctx, models::coproc::rgbfil& unit, const taps& tap,
                                      int width, unsigned c, const local_view<uint8_t>& out) {
    // filter_hal's loop (fused_loop.hpp).
    using models::coproc::rgbfil;
    fused_loop loop(ctx, unit.from_pu(), unit.to_pu());
    fused_loop::trip pack = loop.costed(pack_word), pair = loop.costed(group_pair),
                     unpack = loop.costed(unpack_word);
    int results = 0;
    const auto get_result = [&] {
        const models::fsl_word w = loop.get();
        loop.charge(unpack);
        for (int k = 0; k < 4; ++k)
            *out.at(std::size_t(3 * (4 * results + k) + int(c))) = uint8_t(w.data >> (8 * k));
        loop.stored(out, 4);
        ++results;
    };
    for (int g = 0; g < width / 4; g += 2) {
        for (int gg = g; gg < g + 2; ++gg)
            for (unsigned t = 0; t < rgbfil::taps; ++t) {
                unit.take_direct(tap_word(tap[t], gg), loop.put(pack));
            }
        loop.charge(pair);
        if (g >= 4) get_result();
    }
    while (results < width / 8) get_result();
    loop.settle({&pack, &pair, &unpack});
}

std::vector<std::unique_ptr<models::coproc::rgbfil>>
make_pu0_rgbfil(const config::scope& s, models::microblaze& pu0, pu0_rgbfil_compute& compute) {
    static const char* const channel[3] = {"r", "g", "b"};
    std::vector<std::unique_ptr<models::coproc::rgbfil>> out;
    for (unsigned c = 0; c < 3; ++c) {
        const std::string n = std::string("rgbfil_") + channel[c];
        out.push_back(
            std::make_unique<models::coproc::rgbfil>(("pu0_" + n).c_str(), s.sub("pu0").sub(n)));
        pu0.connect_fsl_master(pu0_rgbfil_compute::port[c], out.back()->from_pu());
        pu0.connect_fsl_slave(pu0_rgbfil_compute::port[c], out.back()->to_pu());
        compute.use(*out.back(), c);
    }
    return out;
}

} // namespace lnt::variants
