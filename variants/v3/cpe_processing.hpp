// V3's processing system (architecture.md "Variant 3"; paper 5.3, Figures 17-23): CPE1 for
// the ROI work (S2-S8) on M, and one scoring element per half of the frame (CPE2, CPE3, ...:
// S9 and S10) on its Ma, Mb and K. The buffers and the mailboxes are wired as in V1 and V2
// (processing_wiring.hpp), so PU0's firmware and its protocol are the same in every variant;
// the elements' ends of the mailboxes are their control FSMs (models/cpe/mailbox_link.hpp),
// wired straight to the mailboxes: the elements are on no bus. PU0 starts CPE1 by the
// "ROI ready" message and a scoring element by each sub-image or strip message, and learns
// they are done from their replies (M free, buffer free, horizon, strip done), on the mailbox
// interrupts of its controller, exactly as it does with MicroBlaze PUs.
#pragma once

#include "models/cpe/roi_cpe.hpp"
#include "models/cpe/scoring_cpe.hpp"
#include "models/mailbox/mailbox.hpp"
#include "variants/common/distribution.hpp"
#include "variants/common/pu0_firmware.hpp"
#include "variants/common/variant.hpp"

#include <memory>
#include <string>
#include <vector>

namespace lnt::variants::v3 {

class cpe_processing_system {
  public:
    // CPE1 and `<scope>.ps_units` scoring elements (`cpe2`, ...), M, Ma, Mb, K and the
    // mailboxes. Checks the geometry and the clocks before anything runs.
    cpe_processing_system(distribution_system& dist, bus_plan& bus);
    // `<scope>.ps_units`, and the mailbox lines the system wires to PU0's controller.
    static unsigned pu0_irqs(const config::scope& s);

    int scoring_count() const { return int(scoring_.size()); }
    models::cpe::roi_cpe& cpe1() { return *cpe1_; }
    models::cpe::scoring_cpe& scoring(int i) { return *scoring_[std::size_t(i)]; }

    void add_pu0_mailboxes(pu_board& pu0);
    processing_targets targets() const;
    // Checks that need every component (the elements share PU0's clock); call after the
    // crossbar exists.
    void check_elaborated(const models::microblaze& pu0);
    // This system's part of a frame's observation, read from the elements' memories.
    void observe(frame_observation& o, uint32_t hist_depth);
    // Starts the control FSMs.
    void run();

  private:
    struct mailbox_pair {
        int a, b; // unit numbers: 0 = PU0, 1 = CPE1, 2.. = scoring elements
        std::unique_ptr<models::mailbox> box;
        std::string name;
    };
    models::cpe::processing_element& element(int unit);
    // The control link of `unit` to `peer`.
    models::cpe::mailbox_link& link(int unit, int peer);
    void cpe1_fsm();
    void scoring_fsm(int index);

    distribution_system& dist_;
    lmb_buffer m_;
    std::vector<lmb_buffer> ma_, mb_, k_;
    std::unique_ptr<models::cpe::roi_cpe> cpe1_;
    std::vector<std::unique_ptr<models::cpe::scoring_cpe>> scoring_;
    std::vector<mailbox_pair> mailboxes_;
    std::vector<std::pair<std::pair<int, int>, models::cpe::mailbox_link*>> links_;
};

} // namespace lnt::variants::v3
