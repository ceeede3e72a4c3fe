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
// A store through a view (pu_ctx::flush charges them as op::store).
constexpr op_mix one_store{0, 0, 1, 0, 0, 0, 0, 0};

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
        if (path_ == path::fused && unit && unit->from_pu().takes_direct()) {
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
    // filter_hal's loop, with what its HAL calls do written out in order: the pu_ctx flush
    // of the result stores before each put_stream and get, put_stream's trips and puts
    // (microblaze::put_stream, fsl_link::put_burst), the FSM's take of each word
    // (coprocessor::latch), get() (fsl_link::get, microblaze::after_fsl) and charge()
    // (microblaze::spend). The PU's time, fraction and counts stay in locals and are settled
    // once; the link and the co-processor keep theirs. Tests: v2 pu0_rgbfil fused vs hal.
    using models::coproc::rgbfil;
    constexpr uint64_t milli = models::microblaze::milli_per_cycle;
    models::microblaze& pu = ctx.pu();
    models::fsl_link& in = unit.from_pu();
    models::fsl_link& back = unit.to_pu();
    sc_core::sc_time now = pu.now();
    uint64_t fraction = pu.fraction_milli(), busy = 0;
    const auto spend = [&](uint64_t m) {
        fraction += m;
        const uint64_t whole = fraction / milli;
        fraction %= milli;
        if (whole) {
            busy += whole;
            now += pu.cycles(whole);
        }
    };
    // A trip of the packing loop before each put, split once into whole cycles and a fraction
    // (as put_stream does).
    const uint64_t body = pu.milli_of(pack_word);
    const uint64_t body_cycles = body / milli, body_fraction = body % milli;
    const sc_core::sc_time body_time = pu.cycles(body_cycles),
                           carried_time = pu.cycles(body_cycles + 1);
    const uint64_t pair_milli = pu.milli_of(group_pair), unpack_milli = pu.milli_of(unpack_word);
    const uint64_t store_milli = pu.cost_millicycles(op::store), store_port = out.extra;
    const uint64_t put_cycles = in.put_cycles(), get_cycles = back.get_cycles();
    // As the HAL calls: put_stream's puts take the PU's cycles, get() the link's.
    const sc_core::sc_time put_time = pu.cycles(put_cycles), get_time = back.cycles(get_cycles);
    uint64_t puts = 0, put_milli = 0, put_stall = 0, gets = 0, get_milli = 0, get_stall = 0;
    uint64_t pairs = 0, stores = 0, pending = 0; // pending: result stores not yet charged
    const auto flush = [&] {
        if (!pending) return;
        spend(pending * store_milli);
        if (store_port) spend(pending * store_port * milli);
        stores += pending;
        pending = 0;
    };
    int results = 0;
    const int words_out = width / 8;
    const auto get_result = [&] {
        flush();
        const sc_core::sc_time asked = now;
        sc_core::sc_time taken;
        const models::fsl_word w = back.take(now, taken);
        now = taken + get_time;
        const uint64_t took = pu.cycles_in(now - asked);
        ++gets;
        get_milli += took * milli;
        get_stall += took > get_cycles ? took - get_cycles : 0;
        busy += took;
        spend(unpack_milli);
        const bool last = results + 1 == words_out;
        for (int k = 0; k < 4; ++k) {
            const std::size_t i = std::size_t(3 * (4 * results + k) + int(c));
            // The last word's stores stay counted in ctx, charged at the PU's next interaction.
            if (last)
                out.store(i, uint8_t(w.data >> (8 * k)));
            else
                *out.at(i) = uint8_t(w.data >> (8 * k));
        }
        if (!last) pending += 4;
        ++results;
    };
    for (int g = 0; g < width / 4; g += 2) {
        flush();
        for (int gg = g; gg < g + 2; ++gg)
            for (unsigned t = 0; t < rgbfil::taps; ++t) {
                fraction += body_fraction;
                if (fraction >= milli) {
                    fraction -= milli;
                    busy += body_cycles + 1;
                    now += carried_time;
                } else {
                    busy += body_cycles;
                    now += body_time;
                }
                const sc_core::sc_time start = in.direct_put(now);
                if (start != now) {
                    const uint64_t waited = pu.cycles_in(start - now);
                    put_stall += waited;
                    put_milli += waited * milli;
                    busy += waited;
                }
                put_milli += put_cycles * milli;
                busy += put_cycles;
                now = start + put_time;
                ++puts;
                unit.take_direct(tap_word(tap[t], gg), in.readable_after(start));
            }
        spend(pair_milli);
        ++pairs;
        if (g >= 4) get_result();
    }
    while (results < words_out) get_result();
    pu.count_charge(pack_word, puts);
    pu.count_charge(group_pair, pairs);
    pu.count_charge(unpack_word, gets);
    pu.count_charge(one_store, stores);
    pu.count_fsl(op::fsl_put, puts, put_milli, put_stall);
    pu.count_fsl(op::fsl_get, gets, get_milli, get_stall);
    pu.settle(now, fraction, busy);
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
