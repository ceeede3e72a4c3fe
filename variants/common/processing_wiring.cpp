#include "variants/common/processing_wiring.hpp"

#include <algorithm>

namespace lnt::variants {

using namespace distribution;

int scoring_units(const config::scope& s, const lnt_params& p, const std::string& what) {
    const int n = int(s.get_int("ps_units", 2, 1, 8, what + " (paper: 2)"));
    auto fail = [&](const std::string& why) { throw config::error(s.prefix() + ": " + why); };
    if (p.dec_height() % (subimage_rows * n))
        fail(s.key("ps_units") + " = " + std::to_string(n) + ": the " +
             std::to_string(p.dec_height()) + " decimated rows do not divide into " +
             std::to_string(n) + " parts of " + std::to_string(subimage_rows) + "-row sub-images");
    if (p.width % (strip_cols * n))
        fail(s.key("ps_units") + " = " + std::to_string(n) + ": the " + std::to_string(p.width) +
             " columns do not divide into " + std::to_string(n) + " parts of " +
             std::to_string(strip_cols) + "-column strips");
    return n;
}

std::vector<std::pair<int, int>> mailbox_pairs(int scoring) {
    std::vector<std::pair<int, int>> pairs{{0, 1}};
    for (int i = 0; i < scoring; ++i) {
        pairs.push_back({0, 2 + i});
        pairs.push_back({1, 2 + i});
        if (i > 0) pairs.push_back({2, 2 + i});
    }
    return pairs;
}

std::unique_ptr<models::mailbox> make_mailbox(const config::scope& s, const std::string& name) {
    auto box = std::make_unique<models::mailbox>(name.c_str(), s.sub(name));
    // Both ends of a double-buffered exchange post a message before reading the other's:
    // with one word each way, both directions fill and both ends wait to send.
    if (box->depth() < 2)
        throw config::error(s.sub(name).key("depth") + " = " + std::to_string(box->depth()) +
                            ": the firmware's double buffering needs at least 2 words each "
                            "way (with 1 both ends wait to send)");
    return box;
}

void add_mailbox_side(bus_plan& bus, models::mailbox& box, const std::string& name, unsigned side,
                      unit_interrupts& irq) {
    constexpr uint64_t mailbox_base = 0x4100'0000; // a 4 KB window per mailbox side
    const region& r = bus.add_slave(name + ".s" + std::to_string(side),
                                    bus.next_window(mailbox_base, 0x1000), 0x1000, box.side(side));
    irq.connect(name, box.irq(side), r.base + models::mailbox::IS,
                models::mailbox::INT_RTA | models::mailbox::INT_STA,
                "a word in or room in " + name);
}

processing_buffers make_processing_buffers(distribution_system& dist, bus_plan& bus,
                                           const std::vector<std::string>& scoring_unit_names) {
    const lnt_params& p = dist.algorithm();
    // architecture.md: M, Ma, Mb 32 KB; K holds one mask strip.
    const uint64_t drow = uint64_t(p.dec_width()) * 3;
    processing_buffers b;
    b.m = dist.make_buffer(bus, "m", 32768, uint64_t(p.roi_pixels()) * 3);
    const uint64_t ps_bytes =
        std::max<uint64_t>(subimage_rows * drow, uint64_t(p.height) * strip_cols * 3);
    for (const std::string& u : scoring_unit_names) {
        b.ma.push_back(dist.make_buffer(bus, u + "_ma", 32768, ps_bytes));
        b.mb.push_back(dist.make_buffer(bus, u + "_mb", 32768, ps_bytes));
        b.k.push_back(dist.make_buffer(bus, u + "_k", 16384, uint64_t(p.height) * strip_cols));
    }
    return b;
}

processing_targets make_targets(const std::vector<std::string>& scoring_unit_names) {
    processing_targets t;
    t.roi = "m";
    t.roi_unit = 1;
    for (std::size_t i = 0; i < scoring_unit_names.size(); ++i) {
        const std::string& u = scoring_unit_names[i];
        t.scoring.push_back({2 + int(i), {u + "_ma", u + "_mb"}, u + "_k"});
    }
    return t;
}

} // namespace lnt::variants
