// CPE2 and CPE3, V3's elements for horizon detection and scoring on their halves (paper 5.3,
// Figures 20, 22, 23): `hd_modules` HD row modules (default 5) working on as many rows of a
// 30 x 320 sub-image in Ma or Mb at once (row sums of non-ground pixels, differences of
// adjacent rows, the comparator for the maximum), then `score_modules` scoring modules
// (default 5) on as many columns of a strip at once, each with the eq. 25 datapath. Ma, Mb
// and K are dual-port BRAMs: the CDMA fills port B, this element uses port A through timed
// ports. Its row sums and the LUT as received are in its own BRAMs (`unit_bram`s).
//
// Each method is one job (processing_element): called with the cycle it starts, it returns the
// cycle it ends. Results are bit-exact with the golden kernels.
#pragma once

#include "lnt/kernels.hpp"
#include "lnt/params.hpp"
#include "models/cpe/processing_element.hpp"
#include "models/memory/bram.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace lnt::models::cpe {

class scoring_cpe : public processing_element {
  public:
    // `buffer[0]`, `buffer[1]`: Ma and Mb (a sub-image's 30 decimated rows of p.dec_width()
    // RGB pixels, or a strip's rows of 20 RGB pixels, from offset 0); `k`: the mask strip
    // (p.height rows of 20 bytes). Parameters under `params` (e.g. `v3.cpe2.*`): hd_modules,
    // score_modules and the datapaths' own. Own memories `<name>.row_sums` (p.dec_height()
    // words: this element's rows, and on the consolidating element every row) and `<name>.lut`.
    scoring_cpe(const sc_core::sc_module_name& name, const config::scope& params,
                const lnt_params& p, memory& ma, memory& mb, memory& k);

    // S9: the non-ground row sums of the 30-row sub-image `sub` in buffer `buf` (0 Ma, 1 Mb)
    // into the row-sum memory at rows sub * 30 ..; mu_s, var_s as CPE1 sent them.
    uint64_t row_sums(uint64_t start, int buf, int sub, const rgb3& mu_s, const rgb3& var_s);
    // S9, on the consolidating element: the horizon from the first `rows` row sums.
    uint64_t horizon(uint64_t start, int rows, int& h);
    // Before S10: the scoring models from the LUT memory (the controller wrote it).
    uint64_t load_models(uint64_t start);
    // S10: the strip in buffer `buf` (its rows from y0 = min(2h, height) down, 20 RGB pixels
    // each) scored into K at rows y0 ..; K's rows above y0 cleared.
    uint64_t score_strip(uint64_t start, int buf, int y0);

    int hd_modules() const { return hd_modules_; }
    int score_modules() const { return score_modules_; }
    // Ports the controller moves words through: row sums to and from the consolidating
    // element, the LUT in.
    bram_port& row_sums_port() { return *row_sums_port_; }
    bram_port& lut_port() { return *lut_port_; }
    unit_bram& row_sums_memory() { return *row_sums_; }
    unit_bram& lut() { return *lut_; }

  private:
    lnt_params p_;
    int hd_modules_ = 5, score_modules_ = 5;
    std::unique_ptr<unit_bram> row_sums_, lut_;
    bram_port* row_sums_port_ = nullptr;
    bram_port* lut_port_ = nullptr;
};

} // namespace lnt::models::cpe
