#include "variants/v1/platform.hpp"

#include "variants/v1/firmware.hpp"

#include <algorithm>

namespace lnt::variants::v1 {
namespace {

std::string unit_name(int unit) {
    return unit == 0 ? "pu0" : unit == 1 ? "pu1" : "pu" + std::to_string(unit);
}

int read_ps_units(config::registry& reg) {
    return int(config::scope(reg, "v1").get_int(
        "ps_units", 2, 1, 8, "sub-image PUs of the processing system (paper: 2)"));
}
// Crossbar ports: PU0, PU1, the PS PUs, CDMA, camera; DDR, CDMA registers, two sides of each
// of the 3n mailboxes, the 7 PU0/PU1 buffers and 3 buffers per PS PU.
unsigned master_count(int ps) {
    return unsigned(2 + ps + 2);
}
unsigned slave_count(int ps) {
    return unsigned(2 + 2 * 3 * ps + 7 + 3 * ps);
}

// Sets a component parameter the variant derives, unless the user gave it.
void derive(config::registry& reg, const std::string& key, int64_t value, const std::string& why) {
    if (!reg.has_value(key)) reg.set(key, std::to_string(value), why);
}

} // namespace

platform::platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p,
                   int frames)
    : sc_module(name),
      ddr("ddr", (derive(reg, "v1.ddr.size_bytes", int64_t(ddr_bytes), "v1 memory map"),
                  config::scope(reg, "v1.ddr"))),
      xbar("xbar", config::scope(reg, "v1.xbar"), master_count(read_ps_units(reg)),
           slave_count(read_ps_units(reg))),
      // V1 moves whole rows, strips and sub-images: 64-beat bursts (PG034 allows 2-256;
      // timing-facts: ~70 % of the bus at 16 beats, up to 99 % at 64).
      dma("cdma", (derive(reg, "v1.cdma.burst_beats", 64, "v1: long transfers"),
                   config::scope(reg, "v1.cdma"))),
      camera("camera", (derive(reg, "v1.camera.width", p.width, "lnt.width"),
                        derive(reg, "v1.camera.height", p.height, "lnt.height"),
                        derive(reg, "v1.camera.buffers", std::clamp(frames, 2, 64),
                               "the stream's length, so a slow pipeline does not lose frames"),
                        derive(reg, "v1.camera.base_address", int64_t(frame_ring_base), "v1 map"),
                        derive(reg, "v1.camera.burst_beats", 64, "v1: long bursts (256 B)"),
                        config::scope(reg, "v1.camera"))),
      p_(p), frames_(frames) {
    const config::scope v1(reg, "v1");
    ps_count_ = read_ps_units(reg);
    check_configuration();

    // Units and their M_AXI_DP on the crossbar: masters 0..ps+1, then CDMA, then camera.
    const int units = 2 + ps_count_;
    for (int u = 0; u < units; ++u) {
        pus.push_back(
            std::make_unique<models::microblaze>(unit_name(u).c_str(), v1.sub(unit_name(u))));
        pus.back()->dp().socket.bind(xbar.master_port(unsigned(u)));
        xbar.name_master(unsigned(u), unit_name(u));
    }
    dma.m_axi.socket.bind(xbar.master_port(unsigned(units)));
    xbar.name_master(unsigned(units), "cdma");
    camera.m_axi.socket.bind(xbar.master_port(unsigned(units + 1)));
    xbar.name_master(unsigned(units + 1), "camera");

    unsigned slave = 0;
    xbar.slave_port(slave).bind(ddr.socket());
    xbar.map(slave++, ddr_base, ddr.size(), "ddr");
    xbar.slave_port(slave).bind(dma.s_axi_lite);
    xbar.map(slave++, cdma_base, 0x1000, "cdma");

    // Mailboxes: PU0-PU1, then for every PS PU: PU0-PS, PU1-PS, and PS0-PSi for i > 0.
    mailbox_pairs_.push_back({0, 1});
    for (int i = 0; i < ps_count_; ++i) {
        mailbox_pairs_.push_back({0, 2 + i});
        mailbox_pairs_.push_back({1, 2 + i});
        if (i > 0) mailbox_pairs_.push_back({2, 2 + i});
    }
    for (std::size_t i = 0; i < mailbox_pairs_.size(); ++i) {
        const std::string n =
            "mb_" + unit_name(mailbox_pairs_[i].a) + "_" + unit_name(mailbox_pairs_[i].b);
        mailboxes.push_back(std::make_unique<models::mailbox>(n.c_str(), v1.sub(n)));
        for (unsigned side = 0; side < 2; ++side) {
            xbar.slave_port(slave).bind(mailboxes.back()->side(side));
            xbar.map(slave++, mailbox_address(unsigned(i), side), 0x1000,
                     n + ".s" + std::to_string(side));
        }
    }

    // PS buffers (architecture.md: Ba, Bb 4 KB; M, Ma, Mb 32 KB); Da/Db, Pa/Pb, K: memory_map.hpp.
    const int64_t row = int64_t(p.width) * 3, drow = row / 2;
    unsigned index = 0;
    make_buffer(ba, "ba", v1.sub("ba"), 4096, uint64_t(2 * row), slave++, index++);
    make_buffer(bb, "bb", v1.sub("bb"), 4096, uint64_t(2 * row), slave++, index++);
    make_buffer(da, "da", v1.sub("da"), 4096, uint64_t(dec_rows_per_buffer * drow), slave++,
                index++);
    make_buffer(db, "db", v1.sub("db"), 4096, uint64_t(dec_rows_per_buffer * drow), slave++,
                index++);
    const uint64_t partition_bytes =
        std::max<uint64_t>(uint64_t(partition_rows * row), uint64_t(consolidation_rows) * p.width);
    make_buffer(pa, "pa", v1.sub("pa"), 32768, partition_bytes, slave++, index++);
    make_buffer(pb, "pb", v1.sub("pb"), 32768, partition_bytes, slave++, index++);
    make_buffer(m, "m", v1.sub("m"), 32768, uint64_t(p.roi_pixels()) * 3, slave++, index++);
    const uint64_t ps_bytes =
        std::max<uint64_t>(uint64_t(subimage_rows * drow), uint64_t(p.height) * strip_cols * 3);
    ma.resize(std::size_t(ps_count_));
    mb.resize(std::size_t(ps_count_));
    k.resize(std::size_t(ps_count_));
    for (int i = 0; i < ps_count_; ++i) {
        const std::string u = unit_name(2 + i);
        make_buffer(ma[i], u + "_ma", v1.sub(u + "_ma"), 32768, ps_bytes, slave++, index++);
        make_buffer(mb[i], u + "_mb", v1.sub(u + "_mb"), 32768, ps_bytes, slave++, index++);
        make_buffer(k[i], u + "_k", v1.sub(u + "_k"), 16384, uint64_t(p.height) * strip_cols,
                    slave++, index++);
    }
    if (slave != slave_count(ps_count_)) throw std::logic_error("v1: crossbar slave count");
    check_elaborated(v1);
    start_firmware();
}

void platform::make_buffer(ps_buffer& buf, const std::string& name, const config::scope& s,
                           uint64_t default_size, uint64_t needed, unsigned slave, unsigned index) {
    derive(s.reg(), s.key("size_bytes"), int64_t(default_size), "v1 buffer size");
    buf.bram = std::make_unique<models::dual_port_bram>(name.c_str(), s);
    if (buf.bram->size() < needed)
        throw config::error("v1 buffer " + name + " (" + s.key("size_bytes") + " = " +
                            std::to_string(buf.bram->size()) + ") cannot hold the " +
                            std::to_string(needed) + " bytes the firmware keeps in it");
    if (buf.bram->size() > 0x10000)
        throw config::error(s.key("size_bytes") + " = " + std::to_string(buf.bram->size()) +
                            ": a PS buffer is at most 64 KB (its window in the memory map)");
    buf.lmb_side = std::make_unique<lmb_attachment>((name + "_lmb").c_str());
    buf.lmb_side->socket.bind(buf.bram->port_a());
    buf.address = bram_address(index);
    xbar.slave_port(slave).bind(buf.bram->port_b());
    xbar.map(slave, buf.address, buf.bram->size(), name);
}

void platform::check_configuration() const {
    auto fail = [](const std::string& what) { throw config::error("v1: " + what); };
    const int n = ps_count_;
    if (p_.shift < 3)
        fail("lnt.shift = " + std::to_string(p_.shift) +
             ": the firmware keeps 15-bit histogram keys (lnt.shift >= 3)");
    if (p_.dec_height() % (subimage_rows * n))
        fail("v1.ps_units = " + std::to_string(n) + ": the " + std::to_string(p_.dec_height()) +
             " decimated rows do not divide into " + std::to_string(n) + " parts of " +
             std::to_string(subimage_rows) + "-row sub-images");
    if (p_.width % (strip_cols * n))
        fail("v1.ps_units = " + std::to_string(n) + ": the " + std::to_string(p_.width) +
             " columns do not divide into " + std::to_string(n) + " parts of " +
             std::to_string(strip_cols) + "-column strips");
    if (p_.height % partition_rows || p_.height % consolidation_rows)
        fail("lnt.height = " + std::to_string(p_.height) + " must be a multiple of " +
             std::to_string(partition_rows) + " and " + std::to_string(consolidation_rows) +
             " (partition and consolidation blocks)");
    if (p_.dec_height() % dec_rows_per_buffer)
        fail("the decimated height must be a multiple of " + std::to_string(dec_rows_per_buffer));
    // LMB layouts (memory_map.hpp) in a 64 KB local memory.
    if (pu0_vsum + uint64_t(p_.width) * 3 * 2 > 0x10000 || 3ull * 2 * p_.width * 3 > pu0_vsum)
        fail("PU0's local memory cannot hold the 5-row decimation window of " +
             std::to_string(p_.width) + "-pixel rows");
    if (uint64_t(p_.roi_pixels()) * 2 > pu1_hist_counts - pu1_hist_keys ||
        pu1_lut + uint64_t(p_.n) * lut_slot_words * 4 > 0x10000)
        fail("PU1's local memory cannot hold the histogram and the LUT");
    if (uint64_t(p_.dec_height()) * 4 > ps_horizon ||
        ps_lut + uint64_t(p_.n) * lut_slot_words * 4 > 0x10000)
        fail("a PS PU's local memory cannot hold the row sums and the LUT");
    if (uint64_t(p_.width) * p_.height * 3 > 0x0010'0000)
        fail("a frame does not fit its 1 MB buffer of the memory map");
}

void platform::check_elaborated(const config::scope& v1) const {
    auto fail = [](const std::string& what) { throw config::error("v1: " + what); };
    // One clock for the PUs: stage cycles of different units are compared and spanned.
    for (const auto& pu : pus)
        if (pu->clock_mhz() != pus[0]->clock_mhz())
            fail(v1.key(pu->basename()) + ".clock_mhz = " + std::to_string(pu->clock_mhz()) +
                 " differs from " + v1.key("pu0") + ".clock_mhz = " +
                 std::to_string(pus[0]->clock_mhz()) + ": the PUs share one clock");
    // Local memories against the layouts of memory_map.hpp.
    const uint64_t lut_bytes = uint64_t(p_.n) * lut_slot_words * 4;
    for (std::size_t u = 0; u < pus.size(); ++u) {
        const uint64_t need = u == 0   ? pu0_vsum + uint64_t(p_.width) * 3 * 2
                              : u == 1 ? pu1_lut + lut_bytes
                                       : ps_lut + lut_bytes;
        if (pus[u]->lmb().size() < need)
            fail(v1.key(pus[u]->basename()) +
                 ".lmb.size_bytes = " + std::to_string(pus[u]->lmb().size()) + " cannot hold the " +
                 std::to_string(need) + " bytes of its firmware's data (memory_map.hpp)");
    }
    const uint64_t ddr_need = sensor_base - ddr_base + uint64_t(frames_) * 4;
    if (ddr.size() < ddr_need)
        fail("v1.ddr.size_bytes = " + std::to_string(ddr.size()) + " is below the " +
             std::to_string(ddr_need) + " bytes the memory map uses");
    if (camera.frame_bytes() != uint64_t(p_.width) * p_.height * 3)
        fail("v1.camera.width x v1.camera.height must be lnt.width x lnt.height (" +
             std::to_string(p_.width) + "x" + std::to_string(p_.height) + ")");
    const unsigned bus = xbar.timing().data_bytes * 8;
    for (const char* key : {"cdma.data_width_bits", "camera.data_width_bits"}) {
        const int64_t w = v1.reg().get_int(v1.key(key), 32, 32, 1024, "");
        if (unsigned(w) != bus)
            fail(v1.key(key) + " = " + std::to_string(w) +
                 " differs from v1.xbar.data_width_bits = " + std::to_string(bus) +
                 " (the model has no width converters)");
    }
}

models::mailbox& platform::mailbox_between(int a, int b, unsigned& side_of_a, uint64_t& address) {
    for (std::size_t i = 0; i < mailbox_pairs_.size(); ++i) {
        const mailbox_pair& pair = mailbox_pairs_[i];
        if ((pair.a == a && pair.b == b) || (pair.a == b && pair.b == a)) {
            side_of_a = pair.a == a ? 0 : 1;
            address = mailbox_address(unsigned(i), side_of_a);
            return *mailboxes[i];
        }
    }
    throw std::logic_error("v1: no mailbox between " + unit_name(a) + " and " + unit_name(b));
}

void platform::start_firmware() {
    pus[0]->run([this](models::microblaze& pu) { pu0_firmware(*this, pu); });
    pus[1]->run([this](models::microblaze& pu) { pu1_firmware(*this, pu); });
    for (int i = 0; i < ps_count_; ++i)
        pus[std::size_t(2 + i)]->run(
            [this, i](models::microblaze& pu) { ps_firmware(*this, pu, i); });
}

} // namespace lnt::variants::v1
