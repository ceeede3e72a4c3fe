#include "variants/common/distribution.hpp"

#include "variants/common/fused_loop.hpp"
#include "variants/common/variant.hpp"

#include <algorithm>

namespace lnt::variants {

using namespace distribution;

// ---- bus_plan ---------------------------------------------------------------------------------

uint64_t bus_plan::next_window(uint64_t base, uint64_t stride) const {
    for (uint64_t a = base;; a += stride)
        if (!map_.find(a)) return a;
}

std::unique_ptr<models::axi_interconnect> bus_plan::connect(const config::scope& s) const {
    auto xbar = std::make_unique<models::axi_interconnect>("xbar", s, unsigned(masters_.size()),
                                                           map_.slaves());
    for (unsigned i = 0; i < masters_.size(); ++i) {
        masters_[i].second->bind(xbar->master_port(i));
        xbar->name_master(i, masters_[i].first);
    }
    for (const region& r : map_.regions()) {
        xbar->slave_port(r.slave).bind(*targets_[r.slave]);
        xbar->map(r.slave, r.base, r.size, r.name);
    }
    return xbar;
}

void derive(config::registry& reg, const std::string& key, int64_t value, const std::string& why) {
    if (!reg.has_value(key)) reg.set(key, std::to_string(value), why);
}

// ---- distribution_system ----------------------------------------------------------------------

namespace {
// Derives the component parameters the block fixes and returns the scope to read them from.
config::scope derived(const config::scope& s, const std::string& name,
                      const std::vector<std::pair<const char*, int64_t>>& values,
                      const std::string& why) {
    for (const auto& [key, value] : values) derive(s.reg(), s.sub(name).key(key), value, why);
    return s.sub(name);
}
} // namespace

distribution_system::distribution_system(const config::scope& s, const lnt_params& p, bus_plan& bus,
                                         unsigned processing_irqs)
    : scope_(s), fused_loops_(variants::fused_loops(s.reg())), p_(p),
      ddr("ddr", derived(s, "ddr", {{"size_bytes", int64_t(ddr_bytes)}}, "the block's DDR map")),
      // Whole rows, strips and sub-images: 64-beat bursts (PG034 allows 2-256; timing-facts:
      // ~70 % of the bus at 16 beats, up to 99 % at 64).
      dma("cdma", derived(s, "cdma", {{"burst_beats", 64}}, "long transfers")),
      camera("camera", derived(s, "camera",
                               {{"width", p.width},
                                {"height", p.height},
                                {"base_address", int64_t(frame_ring_base)},
                                {"burst_beats", 64}},
                               "the frame geometry, the DDR map, long bursts (256 B)")),
      pu0("pu0", s.sub("pu0"), {1}), // T_S has no kernel loops
      pu0_irq("pu0", s, 2 + processing_irqs) {
    check_configuration();
    pu0.irq.bind(pu0_irq.intc.irq());
    pu0_irq.connect("cdma", dma.irq(), cdma_base + models::cdma::CDMASR,
                    models::cdma::SR_IOC_IRQ | models::cdma::SR_ERR_IRQ,
                    "the CDMA to finish a transfer");
    pu0_irq.connect("camera", camera.irq(), camera_base + models::camera::ISR,
                    models::camera::INT_FRAME_READY, "a frame from the camera");
    bus.add_master("pu0", pu0.dp().socket);
    bus.add_slave("ddr", ddr_base, ddr.size(), ddr.socket());
    bus.add_slave("cdma", cdma_base, 0x1000, dma.s_axi_lite);
    bus.add_slave("camera", camera_base, 0x1000, camera.s_axi_lite);
    bus.add_slave("pu0_intc", bus.next_window(intc_base, 0x1000), 0x1000, pu0_irq.intc.s_axi_lite);
    // architecture.md: Ba, Bb 4 KB; Da/Db, Pa/Pb: distribution_layout.hpp.
    const uint64_t row = uint64_t(p.width) * 3, drow = row / 2;
    const uint64_t partition_bytes =
        std::max<uint64_t>(partition_rows * row, uint64_t(consolidation_rows) * p.width);
    ba = make_buffer(bus, "ba", 4096, 2 * row);
    bb = make_buffer(bus, "bb", 4096, 2 * row);
    da = make_buffer(bus, "da", 4096, dec_rows_per_buffer * drow);
    db = make_buffer(bus, "db", 4096, dec_rows_per_buffer * drow);
    pa = make_buffer(bus, "pa", 32768, partition_bytes);
    pb = make_buffer(bus, "pb", 32768, partition_bytes);
}

lmb_buffer distribution_system::make_buffer(bus_plan& bus, const std::string& name,
                                            uint64_t default_size, uint64_t needed) {
    const config::scope s = scope_.sub(name);
    derive(s.reg(), s.key("size_bytes"), int64_t(default_size), "buffer size");
    lmb_buffer buf;
    buf.bram = std::make_unique<models::dual_port_bram>(name.c_str(), s);
    if (buf.bram->size() < needed)
        throw config::error(scope_.prefix() + " buffer " + name + " (" + s.key("size_bytes") +
                            " = " + std::to_string(buf.bram->size()) + ") cannot hold the " +
                            std::to_string(needed) + " bytes the firmware keeps in it");
    if (buf.bram->size() > buffer_window)
        throw config::error(s.key("size_bytes") + " = " + std::to_string(buf.bram->size()) +
                            ": an on-chip buffer is at most 64 KB (its window in the map)");
    buf.port_a_side = std::make_unique<port_a_attachment>((name + "_lmb").c_str());
    buf.port_a_side->socket.bind(buf.bram->port_a());
    buf.address = bus.next_window(buffer_base, buffer_window);
    bus.add_slave(name, buf.address, buf.bram->size(), buf.bram->port_b());
    return buf;
}

void distribution_system::connect(bus_plan& bus) {
    bus.add_master("cdma", dma.m_axi.socket);
    bus.add_master("camera", camera.m_axi.socket);
    xbar = bus.connect(scope_.sub("xbar"));
    map_ = &bus.map();
}

pu_board distribution_system::pu0_board() {
    pu_board b{pu0, *map_, p_, log, {}, "pu0_intc", pu0_irq.sources, {}, {}, {}};
    const uint64_t row = uint64_t(p_.width) * 3;
    b.lmb.emplace("ring", local_region(pu0.lmb(), pu0_ring, 3 * 2 * row));
    b.lmb.emplace("vsum", local_region(pu0.lmb(), pu0_vsum, row * 2));
    b.lmb.emplace("horizon", local_region(pu0.lmb(), pu0_horizon, 4));
    for (auto [name, buf] :
         {std::pair{"ba", &ba}, {"bb", &bb}, {"da", &da}, {"db", &db}, {"pa", &pa}, {"pb", &pb}})
        b.lmb.emplace(name, local_region(*buf->bram, 0, buf->bram->size()));
    return b;
}

local_layout distribution_system::pu0_layout() const {
    const uint64_t row = uint64_t(p_.width) * 3;
    local_layout l;
    // Estimate: decimation, partition and consolidation loops and the CDMA/mailbox drivers.
    l.code_bytes = 12 * 1024;
    l.add("decimation window", pu0_ring, 3 * 2 * row)
        .add("decimation scratch", pu0_vsum, row * 2)
        .add("horizon", pu0_horizon, 4);
    return l;
}

frame_observation distribution_system::observe(int frame) {
    frame_observation o;
    const uint64_t dec_bytes = uint64_t(p_.dec_width()) * p_.dec_height() * 3;
    o.decimated = {std::vector<uint8_t>(dec_bytes), ddr.name(), decimated_base, 1};
    ddr.peek(decimated_base - ddr_base, o.decimated.value.data(), dec_bytes);
    o.mask = {std::vector<uint8_t>(std::size_t(p_.width) * p_.height), ddr.name(),
              mask_address(frame), 1};
    ddr.peek(mask_address(frame) - ddr_base, o.mask.value.data(), o.mask.value.size());
    uint32_t h = 0;
    pu0.lmb().peek(pu0_horizon, &h, 4);
    o.horizon_at_pu0 = {int(h), pu0.lmb().name(), pu0_horizon, 4};
    o.roi_valid = log.frame(frame).roi_valid;
    return o;
}

void distribution_system::check_configuration() const {
    auto fail = [&](const std::string& what) {
        throw config::error(scope_.prefix() + ": " + what);
    };
    if (p_.shift < 3)
        fail("lnt.shift = " + std::to_string(p_.shift) +
             ": the firmware keeps 15-bit histogram keys (lnt.shift >= 3)");
    if (p_.height % partition_rows || p_.height % consolidation_rows)
        fail("lnt.height = " + std::to_string(p_.height) + " must be a multiple of " +
             std::to_string(partition_rows) + " and " + std::to_string(consolidation_rows) +
             " (partition and consolidation blocks)");
    if (p_.dec_height() % dec_rows_per_buffer)
        fail("the decimated height must be a multiple of " + std::to_string(dec_rows_per_buffer));
    if (p_.width % strip_cols)
        fail("lnt.width = " + std::to_string(p_.width) + " is not a multiple of the " +
             std::to_string(strip_cols) + "-column strips");
    if (uint64_t(p_.width) * p_.height * 3 > 0x0010'0000)
        fail("a frame does not fit its 1 MB buffer of the memory map: lnt.width x lnt.height = " +
             std::to_string(p_.width) + " x " + std::to_string(p_.height) +
             " x 3 bytes = " + std::to_string(uint64_t(p_.width) * p_.height * 3) +
             " > 1048576, the DDR map's fixed frame-buffer size");
}

void distribution_system::check_elaborated(const std::vector<models::microblaze*>& units) {
    auto fail = [&](const std::string& what) {
        throw config::error(scope_.prefix() + ": " + what);
    };
    // One clock for the PUs: stage cycles of different units are compared and spanned.
    for (const models::microblaze* pu : units)
        if (pu->clock_mhz() != pu0.clock_mhz())
            fail(scope_.key(pu->basename()) + ".clock_mhz = " + std::to_string(pu->clock_mhz()) +
                 " differs from " + scope_.key("pu0") +
                 ".clock_mhz = " + std::to_string(pu0.clock_mhz()) + ": the PUs share one clock");
    pu0_layout().check_and_report(pu0, scope_.key("pu0.lmb.size_bytes"));
    // Memories on PU0's local bus run at its clock (LMB_Clk is the processor's).
    models::check_unit_clock(pu0.lmb(), pu0);
    for (const lmb_buffer* b : {&ba, &bb, &da, &db, &pa, &pb})
        models::check_unit_clock(*b->bram, pu0);
    const uint64_t ddr_need = sensor_address(sensor_ring - 1) + 4 - ddr_base;
    if (ddr.size() < ddr_need)
        fail(scope_.key("ddr.size_bytes") + " = " + std::to_string(ddr.size()) + " is below the " +
             std::to_string(ddr_need) + " bytes the memory map uses");
    camera.check_ring_inside(frame_ring_base, decimated_base - frame_ring_base,
                             "the DDR map's frame-ring window");
    camera.check_burst_fits(xbar->timing().max_burst_beats, scope_.key("xbar.max_burst_beats"));
    if (dma.burst_beats() > xbar->timing().max_burst_beats)
        fail(scope_.key("cdma.burst_beats") + " = " + std::to_string(dma.burst_beats()) +
             " exceeds " + scope_.key("xbar.max_burst_beats") + " = " +
             std::to_string(xbar->timing().max_burst_beats) +
             ": the interconnect would reject the CDMA's bursts");
    if (camera.frame_bytes() != uint64_t(p_.width) * p_.height * 3)
        fail(scope_.key("camera.width") + " x " + scope_.key("camera.height") +
             " must be lnt.width x lnt.height (" + std::to_string(p_.width) + "x" +
             std::to_string(p_.height) + ")");
    const unsigned bus = xbar->timing().data_bytes * 8;
    for (const char* key : {"cdma.data_width_bits", "camera.data_width_bits"}) {
        const int64_t w = scope_.reg().get_int(scope_.key(key), 32, 32, 1024, "");
        if (unsigned(w) != bus)
            fail(scope_.key(key) + " = " + std::to_string(w) + " differs from " +
                 scope_.key("xbar.data_width_bits") + " = " + std::to_string(bus) +
                 " (the model has no width converters)");
    }
}

} // namespace lnt::variants
