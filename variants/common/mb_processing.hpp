// The MicroBlaze processing system V1 and V2 share (architecture.md, Variants 1-2; paper 5.1,
// Figures 6-8, 11): PU1 with the ROI memory M on its LMB, the scoring PUs with their Ma/Mb
// and K buffers, and the mailboxes between every pair that talks. V2 adds co-processors on the
// PUs' FSL ports and replaces the compute hooks; the wiring here stays.
#pragma once

#include "models/mailbox/mailbox.hpp"
#include "variants/common/distribution.hpp"
#include "variants/common/processing_firmware.hpp"
#include "variants/common/pu0_firmware.hpp"
#include "variants/common/variant.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace lnt::variants {

class mb_processing_system {
  public:
    // PU1 and the scoring PUs (`<scope>.ps_units` of them) as masters after PU0; M, Ma, Mb, K
    // and the mailboxes as slaves. Checks the geometry before anything runs.
    mb_processing_system(distribution_system& dist, bus_plan& bus);
    // `<scope>.ps_units`, and the mailbox lines the system wires to PU0's controller.
    static int units(const config::scope& s);
    static unsigned pu0_irqs(const config::scope& s);

    int ps_count() const { return int(ps_.size()); }
    models::microblaze& pu1() { return *pu1_; }
    models::microblaze& ps(int i) { return *ps_[std::size_t(i)]; }
    std::vector<models::microblaze*> units();

    // Boards of PU1 and scoring PU `i`; `add_pu0_mailboxes` gives PU0's board its ends.
    pu_board pu1_board();
    pu_board ps_board(int i);
    void add_pu0_mailboxes(pu_board& pu0);
    processing_targets targets() const;
    // Checks that need the components (local memory layouts); call after the crossbar exists.
    void check_elaborated();
    // This system's part of a frame's observation (PU1's statistics, histogram and LUT; row
    // sums; every scoring PU's received LUT).
    void observe(frame_observation& o, uint32_t hist_depth);

    // Starts the firmware: PU1 and every scoring PU with these hooks; `ps` gives scoring PU
    // i's (a variant whose hooks drive per-PU hardware gives each its own).
    void run(pu1_compute& pu1, const std::function<ps_compute&(int)>& ps);

  private:
    struct mailbox_pair {
        int a, b; // unit numbers: 0 = PU0, 1 = PU1, 2.. = scoring PUs
        std::unique_ptr<models::mailbox> box;
        std::string name;
    };
    local_layout pu1_layout() const;
    local_layout ps_layout() const;
    void add_mailboxes(pu_board& b, int unit);
    unit_interrupts& interrupts_of(int unit);

    distribution_system& dist_;
    std::unique_ptr<models::microblaze> pu1_;
    std::vector<std::unique_ptr<models::microblaze>> ps_;
    std::vector<std::unique_ptr<unit_interrupts>> irq_; // PU1's, then each scoring PU's
    lmb_buffer m_;
    std::vector<lmb_buffer> ma_, mb_, k_;
    std::vector<mailbox_pair> mailboxes_;
};

} // namespace lnt::variants
