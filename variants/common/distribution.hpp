// The data distribution system, one block every variant shares (architecture.md; paper 5.1,
// Figures 6, 11, 17): camera, DDR, the AXI crossbar, the CDMA, PU0 and its buffers Ba/Bb,
// Da/Db, Pa/Pb. A variant builds its address map (this block's regions, then its processing
// system's), constructs the block with it, and binds its own units to the crossbar ports the
// map names. The block is not a SystemC module of its own: its components are the variant's
// children (`v1.ddr`, `v1.pu0`), so statistics, traces and parameters keep the variant's name.
#pragma once

#include "config/params.hpp"
#include "lnt/params.hpp"
#include "models/axi/axi_interconnect.hpp"
#include "models/camera/camera.hpp"
#include "models/cdma/cdma.hpp"
#include "models/memory/bram.hpp"
#include "models/memory/ddr.hpp"
#include "models/microblaze/microblaze.hpp"
#include "variants/common/address_map.hpp"
#include "variants/common/bsp.hpp"
#include "variants/common/distribution_layout.hpp"
#include "variants/common/stage_log.hpp"

#include <memory>
#include <string>
#include <tlm_utils/simple_initiator_socket.h>
#include <vector>

namespace lnt::variants {

struct frame_observation;

// Binds a dual-port BRAM's port A to a unit's local bus. The unit reaches the bytes directly
// (variants/common/pu_context.hpp); the socket is the wiring that says so.
class port_a_attachment : public sc_core::sc_module {
  public:
    explicit port_a_attachment(const sc_core::sc_module_name& name) : sc_module(name) {}
    tlm_utils::simple_initiator_socket<port_a_attachment> socket{"socket"};
};

// An on-chip buffer: a dual-port BRAM, port A on its unit's LMB (or datapath), port B on AXI
// at the map region of the same name.
struct lmb_buffer {
    std::unique_ptr<models::dual_port_bram> bram;
    std::unique_ptr<port_a_attachment> port_a_side;
    uint64_t address = 0;
};

// The bus as the components are created: every slave's region (the address map) with its
// target socket, every master with its initiator socket. `connect` builds the crossbar from
// it, so the map, the slave ports and the wiring are one table.
class bus_plan {
  public:
    using target = tlm::tlm_target_socket<32>;
    using initiator = tlm::tlm_initiator_socket<32>;

    const region& add_slave(const std::string& name, uint64_t base, uint64_t size, target& t) {
        targets_.push_back(&t);
        return map_.add(name, base, size);
    }
    void add_master(const std::string& name, initiator& i) { masters_.push_back({name, &i}); }
    // The first free window of `stride` bytes from `base` (on-chip buffers, mailboxes).
    uint64_t next_window(uint64_t base, uint64_t stride) const;
    const address_map& map() const { return map_; }
    // Creates the crossbar `xbar` (parameters under `s`) and binds every port.
    std::unique_ptr<models::axi_interconnect> connect(const config::scope& s) const;

  private:
    address_map map_;
    std::vector<target*> targets_;
    std::vector<std::pair<std::string, initiator*>> masters_;
};

// Sets a component parameter the variant derives, unless the user gave it.
void derive(config::registry& reg, const std::string& key, int64_t value, const std::string& why);

class distribution_system {
  public:
    // `s` is the variant's scope (`v1`): parameters are `v1.ddr.*`, `v1.pu0.*`, ... . Checks
    // the configuration against the algorithm's parameters (config::error naming the
    // parameter) before anything runs. Adds this block's slaves to `bus` (DDR, CDMA, Ba, Bb,
    // Da, Db, Pa, Pb) and PU0 as its first master. PU0's interrupt controller has the CDMA's
    // and the camera's lines and `processing_irqs` the processing system wires.
    distribution_system(const config::scope& s, const lnt_params& p, bus_plan& bus,
                        unsigned processing_irqs);

    // An on-chip buffer on the bus as region `name` (parameters `<scope>.<name>.*`, default
    // size `default_size`); `needed`: the bytes the firmware keeps in it.
    lmb_buffer make_buffer(bus_plan& bus, const std::string& name, uint64_t default_size,
                           uint64_t needed);
    // Adds the CDMA and the camera as the last masters and builds the crossbar: call once every
    // unit is on `bus`.
    void connect(bus_plan& bus);
    // PU0's board: its processor, its buffers, the CDMA and camera interrupts, the map. The
    // variant adds its mailboxes.
    pu_board pu0_board();
    // PU0's local memory as its firmware lays it out.
    local_layout pu0_layout() const;
    // This block's part of a frame's observation: the decimated frame and the mask in DDR, the
    // horizon as PU0 received it.
    struct frame_observation observe(int frame);
    // Checks that need every component (clocks, memory sizes, widths); call after `connect`.
    void check_elaborated(const std::vector<models::microblaze*>& units);

    const config::scope& scope() const { return scope_; }
    // sim.fused_loops (fused_loop.hpp), declared for every variant: V2's and V3's PUs step their
    // co-processors' rows fused; V1's PUs have no co-processors, so it changes nothing there.
    bool fused_loops() const { return fused_loops_; }
    const address_map& map() const { return *map_; }
    const lnt_params& algorithm() const { return p_; }

  private:
    // Declared first: the components below are built from them.
    config::scope scope_;
    bool fused_loops_;
    lnt_params p_;
    const address_map* map_ = nullptr;

  public:
    stage_log log;
    models::ddr ddr;
    models::cdma dma;
    models::camera camera;
    models::microblaze pu0;
    unit_interrupts pu0_irq;
    lmb_buffer ba, bb, da, db, pa, pb;
    std::unique_ptr<models::axi_interconnect> xbar;

  private:
    void check_configuration() const;
};

} // namespace lnt::variants
