// Variant 1: MPSoC of MicroBlaze PUs on an AXI interconnect with a CDMA and mailboxes
// (architecture.md "Variant 1"; paper 5.1, Figures 6-8). This file is the wiring only; the
// firmware is in firmware.cpp, the shared layout in memory_map.hpp.
#pragma once

#include "config/params.hpp"
#include "lnt/params.hpp"
#include "models/axi/axi_interconnect.hpp"
#include "models/camera/camera.hpp"
#include "models/cdma/cdma.hpp"
#include "models/mailbox/mailbox.hpp"
#include "models/memory/bram.hpp"
#include "models/memory/ddr.hpp"
#include "models/microblaze/microblaze.hpp"
#include "variants/common/stage_log.hpp"
#include "variants/v1/memory_map.hpp"

#include <functional>
#include <memory>
#include <string>
#include <tlm_utils/simple_initiator_socket.h>
#include <vector>

namespace lnt::variants::v1 {

// Binds a dual-port BRAM's port A to a PU's data LMB. The PU reaches the bytes directly
// (variants/common/pu_context.hpp); the socket is the wiring that says so.
class lmb_attachment : public sc_core::sc_module {
  public:
    explicit lmb_attachment(const sc_core::sc_module_name& name) : sc_module(name) {}
    tlm_utils::simple_initiator_socket<lmb_attachment> socket{"socket"};
};

// A PS buffer: dual-port BRAM, port A on its PU's LMB, port B on AXI at `address`.
struct ps_buffer {
    std::unique_ptr<models::dual_port_bram> bram;
    std::unique_ptr<lmb_attachment> lmb_side;
    uint64_t address = 0;
};

// Called when frame `frame`'s mask is in DDR, at that (local) time of PU0.
using frame_done_callback = std::function<void(int frame, uint64_t cycle)>;

class platform : public sc_core::sc_module {
  public:
    // Declares every `v1.*` parameter in `reg` and checks the configuration against the
    // algorithm's parameters: throws config::error naming the parameter or buffer that does
    // not fit, before anything runs. `frames` is the stream's length (the firmware stops
    // after it).
    platform(const sc_core::sc_module_name& name, config::registry& reg, const lnt_params& p,
             int frames);

    int ps_count() const { return ps_count_; }
    const lnt_params& algorithm() const { return p_; }
    int frames() const { return frames_; }

    // Mailbox between two units: `a` and `b` are unit numbers (0 = PU0, 1 = PU1, 2.. = PS PUs).
    models::mailbox& mailbox_between(int a, int b, unsigned& side_of_a, uint64_t& address_of_a);

    models::ddr ddr;
    models::axi_interconnect xbar;
    models::cdma dma;
    models::camera camera;
    std::vector<std::unique_ptr<models::mailbox>> mailboxes;
    std::vector<std::unique_ptr<models::microblaze>> pus; // PU0, PU1, PS PUs
    ps_buffer ba, bb, da, db, pa, pb, m;
    std::vector<ps_buffer> ma, mb, k; // per PS PU

    stage_log log;
    frame_done_callback on_frame_done;
    uint64_t mask_address(int frame) const { return mask_base + uint64_t(frame % 8) * mask_stride; }
    uint64_t sensor_address(int frame) const { return sensor_base + uint64_t(frame) * 4; }

  private:
    struct mailbox_pair {
        int a, b;
    };
    void make_buffer(ps_buffer& buf, const std::string& name, const config::scope& s,
                     uint64_t default_size, uint64_t needed, unsigned slave, unsigned index);
    void check_configuration() const;
    // Checks that need the components: clocks, local memory sizes, DDR size, widths.
    void check_elaborated(const config::scope& v1) const;
    void start_firmware();

    lnt_params p_;
    int frames_;
    int ps_count_;
    std::vector<mailbox_pair> mailbox_pairs_;
};

} // namespace lnt::variants::v1
