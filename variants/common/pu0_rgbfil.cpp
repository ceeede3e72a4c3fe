#include "variants/common/pu0_rgbfil.hpp"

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
} // namespace

void pu0_rgbfil_compute::decimate_row(pu_ctx& ctx, const local_view<uint8_t> (&rows)[5], int width,
                                      local_view<uint16_t>, local_view<uint8_t> out) {
    using models::coproc::command_word;
    using models::coproc::rgbfil;
    const int groups = width / 4;
    words_.resize(2 * rgbfil::taps);
    for (unsigned c = 0; c < 3; ++c) {
        // The tap rows' bytes of this channel, their range checked once (the last byte each
        // row is read at) rather than on every byte.
        const uint8_t* tap[rgbfil::taps];
        for (unsigned t = 0; t < rgbfil::taps; ++t) {
            rows[t].at(std::size_t(3 * (width - 1)) + c);
            tap[t] = rows[t].at(c);
        }
        ctx.charge(channel_setup);
        ctx.put(port[c], command_word(rgbfil::op_filter_row, uint32_t(width)), true);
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
        for (int g = 0; g < groups; g += 2) {
            std::size_t n = 0;
            for (int gg = g; gg < g + 2; ++gg)
                for (unsigned t = 0; t < rgbfil::taps; ++t) {
                    uint32_t word = 0;
                    for (int k = 0; k < 4; ++k)
                        word |= uint32_t{tap[t][3 * (4 * gg + k)]} << (8 * k);
                    words_[n++] = word;
                }
            ctx.put_stream(port[c], words_.data(), n, pack_word);
            ctx.charge(group_pair);
            if (g >= 4) get_result();
        }
        while (results < width / 8) get_result();
    }
}

std::vector<std::unique_ptr<models::coproc::rgbfil>> make_pu0_rgbfil(const config::scope& s,
                                                                     models::microblaze& pu0) {
    static const char* const channel[3] = {"r", "g", "b"};
    std::vector<std::unique_ptr<models::coproc::rgbfil>> out;
    for (unsigned c = 0; c < 3; ++c) {
        const std::string n = std::string("rgbfil_") + channel[c];
        out.push_back(
            std::make_unique<models::coproc::rgbfil>(("pu0_" + n).c_str(), s.sub("pu0").sub(n)));
        pu0.connect_fsl_master(pu0_rgbfil_compute::port[c], out.back()->from_pu());
        pu0.connect_fsl_slave(pu0_rgbfil_compute::port[c], out.back()->to_pu());
    }
    return out;
}

} // namespace lnt::variants
