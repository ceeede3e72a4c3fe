// CPE2 and CPE3, V3's elements for horizon detection and scoring on their halves (paper 5.3,
// Figures 20, 22, 23): `hd_modules` HD row modules (default 5) working on as many rows of a
// 30 x 320 sub-image in Ma or Mb at once (row sums of non-ground pixels, differences of
// adjacent rows, the comparator for the maximum), then `score_modules` scoring modules
// (default 5) on as many columns of a strip at once, each with the eq. 25 datapath. Ma, Mb
// and K are dual-port BRAMs: the CDMA fills port B, this element uses port A through timed
// ports. Its row sums and the LUT as received are in its own BRAMs (`unit_bram`s), each with a
// port for the datapath and one for the controller (`row_sums_port()`, `lut_port()`).
//
// Each method is one job (processing_element): called with the cycle it starts, it returns the
// cycle it ends. Results are bit-exact with the golden kernels. The datapaths, their schedules
// and what limits each job: models/README.md, "CPE2, CPE3"; the slices: hd_datapath.hpp and
// score_datapath.hpp.
//
// Simulation: a pixel's ground test (for the job's statistics) and its verdict (for the loaded
// models) are pure functions of its shifted colour, so the element computes them through the
// slices on a colour's first sight and remembers them (models/common/colour_memo.hpp, as V2's HD
// and S do); every pixel is still scheduled and its slice operations counted
// (`timed_slice::count`).
#pragma once

#include "lnt/kernels.hpp"
#include "lnt/params.hpp"
#include "models/common/colour_memo.hpp"
#include "models/cpe/processing_element.hpp"
#include "models/dsp48e1/four12.hpp"
#include "models/dsp48e1/hd_datapath.hpp"
#include "models/dsp48e1/score_datapath.hpp"
#include "models/memory/bram.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace lnt::models::cpe {

using dsp48e1::four12_lanes;
using dsp48e1::hd_not_ground;
using dsp48e1::hd_registers;
using dsp48e1::hd_slices;
using dsp48e1::score_model_accepts;
using dsp48e1::score_registers;
using dsp48e1::score_slices;

class scoring_cpe : public processing_element {
  public:
    // `buffer[0]`, `buffer[1]`: Ma and Mb (a sub-image's 30 decimated rows of p.dec_width()
    // RGB pixels, or a strip's rows of 20 RGB pixels, from offset 0); `k`: the mask strip
    // (p.height rows of 20 bytes). Parameters under `params` (e.g. `v3.cpe2.*`): hd_modules,
    // score_modules and the datapaths' own. Own memories `<name>.row_sums` (p.dec_height()
    // words: this element's rows, and on the consolidating element every row) and `<name>.lut`.
    // Ports (`port.<name>.*`): ma, mb, k, and row_sums, lut (the datapath's) and row_sums_io,
    // lut_io (the controller's). Too small a memory is a config::error naming its size key.
    scoring_cpe(const sc_core::sc_module_name& name, const config::scope& params,
                const lnt_params& p, memory& ma, memory& mb, memory& k);

    static constexpr int sub_rows = 30;   // rows of a sub-image (Fig. 20)
    static constexpr int strip_cols = 20; // columns of a strip (Fig. 23)

    // S9: the non-ground row sums of the 30-row sub-image `sub` in buffer `buf` (0 Ma, 1 Mb)
    // into the row-sum memory at rows sub * 30 ..; mu_s, var_s as CPE1 sent them.
    uint64_t row_sums(uint64_t start, int buf, int sub, const rgb3& mu_s, const rgb3& var_s);
    // S9, on the consolidating element: the horizon from the first `rows` row sums.
    uint64_t horizon(uint64_t start, int rows, int& h);
    // Before S10: the scoring models from the LUT memory (the controller wrote it).
    uint64_t load_models(uint64_t start);
    // S10: the strip in buffer `buf` (its rows from y0 = min(2h, height) down, 20 RGB pixels
    // each: full-resolution row y0 + i at offset 60 i) scored into K at rows y0 ..; K's rows
    // above y0 cleared. Throws std::logic_error before any load_models.
    uint64_t score_strip(uint64_t start, int buf, int y0);

    int hd_modules() const { return hd_modules_; }
    int score_modules() const { return score_modules_; }
    // Ports the controller moves words through: row sums to and from the consolidating
    // element, the LUT in.
    bram_port& row_sums_port() { return *row_sums_port_; }
    bram_port& lut_port() { return *lut_port_; }
    unit_bram& row_sums_memory() { return *row_sums_; }
    unit_bram& lut() { return *lut_; }
    // Models load_models put in the register file (used slots with W > 0).
    std::size_t loaded_models() const { return models_.size(); }
    unsigned divider_cycles() const { return divider_cycles_; }

  private:
    bool ground_cached(std::size_t module, uint32_t r, uint32_t g, uint32_t b, uint64_t at);
    bool verdict_cached(std::size_t module, uint32_t r, uint32_t g, uint32_t b, uint64_t first);
    bram_port& buffer_port(int buf, const char* job);

    lnt_params p_;
    int hd_modules_ = 5, score_modules_ = 5;
    unsigned divider_cycles_ = 72;
    std::unique_ptr<unit_bram> row_sums_, lut_;
    bram_port* buffer_ports_[2] = {nullptr, nullptr};
    bram_port* k_port_ = nullptr;
    bram_port* row_sums_own_ = nullptr; // the datapath's port on the row sums
    bram_port* row_sums_port_ = nullptr;
    bram_port* lut_own_ = nullptr;
    bram_port* lut_port_ = nullptr;
    std::vector<hd_slices> hd_;
    std::vector<score_slices> score_;

    // HD: the statistics registers (loaded at a job whose statistics differ).
    hd_registers hd_regs_;
    rgb3 hd_mu_{}, hd_var_{};

    // Scoring: the model register file (loaded models in slot order).
    std::vector<score_registers> models_;

    // The simulator's memos per shifted colour: g for the loaded statistics, the verdict for
    // the loaded models.
    colour_memo ground_memo_, verdict_memo_; // verdict_memo_ renewed: models loaded
    // score_strip's scratch: each pixel's final cycle, the K writes' cycles.
    std::vector<uint64_t> final_at_, k_writes_;

    uint64_t &hd_pixels_, &scored_pixels_, &model_tests_, &invalid_models_;
};

} // namespace lnt::models::cpe
