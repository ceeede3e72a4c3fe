// V2's S2 mean and S3 variance on PU1: the firmware that drives RGBM and RGBV
// (models/coproc/rgbm.hpp, rgbv.hpp). PU1 streams the ROI from its local memory M as it lies
// there, interleaved R G B bytes, one lw and one put a word (three words for four pixels); the
// co-processors' byte-lane muxes route each byte to its channel's slice. A call: the command
// (cput, n pixels), one parameter word (the shift P+Q; for RGBV also the three means), the
// ROI's words, then three gets for the channels' results, which the co-processors have already
// shifted by P+Q. The results equal V1's pu1_compute::roi_mean / roi_variance (the golden
// kernels) bit for bit. S2's histogram stays V1's software (the pu1_compute default).
#pragma once

#include "variants/common/processing_firmware.hpp"

namespace lnt::variants::v2 {

class roi_stats_engine {
  public:
    // FSL ports of PU1: master `rgbm_port` puts on RGBM's from_pu(), slave `rgbm_port` gets
    // from its to_pu(); likewise RGBV.
    roi_stats_engine(unsigned rgbm_port, unsigned rgbv_port);
    // S2: mu_k = (sum of z_k) >> log2_n over the n pixels of `roi` (3n bytes).
    rgb3 mean(pu_ctx& ctx, byte_view roi, int n, int log2_n);
    // S3: sigma^2_k = (sum of (z_k - mu_k)^2) >> log2_n, mu the 8-bit mean of S2.
    rgb3 variance(pu_ctx& ctx, byte_view roi, int n, int log2_n, const rgb3& mu);

  private:
    void stream(pu_ctx& ctx, unsigned port, byte_view roi, int n);
    rgb3 results(pu_ctx& ctx, unsigned port, const char* what);

    unsigned rgbm_port_, rgbv_port_;
};

} // namespace lnt::variants::v2
