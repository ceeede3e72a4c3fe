#include "models/microblaze/loop_costs.hpp"

#include <stdexcept>
#include <string>

namespace lnt::models {
namespace {

constexpr const char* estimate =
    "estimate: the code mb-gcc -O2 is assumed to emit for the kernel's C++, not compiled code";

constexpr op alu = op::alu, load = op::load, store = op::store, mul = op::mul, bs = op::bshift,
             div = op::div, taken = op::branch_taken, not_taken = op::branch_not_taken,
             taken_no_slot = op::branch_taken_unfilled;
constexpr bool view = true;

loop_cost entry(const char* name, int stage, const char* trip, std::vector<insn> sequence,
                const char* note) {
    loop_cost c{name, stage, trip, std::move(sequence), estimate, note, {}};
    for (const insn& i : c.sequence)
        if (!i.via_view) c.mix.n[static_cast<std::size_t>(i.cls)] += i.count;
    return c;
}
loop_cost entry(lnt::loop id, std::vector<insn> sequence, const char* note = "") {
    return entry(lnt::info(id).name, lnt::info(id).stage, lnt::info(id).trip, std::move(sequence),
                 note);
}

// adj(CMS) and det(CMS) of one model: S7 for each training model, S8 for an updated slot.
std::vector<insn> inverse_sequence() {
    return {
        {12, load, "lwi: the six 64-bit CMS entries (LMB)"},
        {60, mul,
         "mul, mulhu: 15 products of 64-bit operands in software (12 for the six 2x2 minors, 3 "
         "for the determinant), 4 each"},
        {90, alu, "add, addc: those 15 products' partial sums, 6 each"},
        {20, alu, "rsubk, addk, addc: the minors' differences, the determinant's sum"},
        {12, store, "swi: the six 64-bit ACMS entries (LMB)"},
        {2, taken, "brlid, rtsd: call of and return from the routine"},
    };
}
constexpr const char* inverse_note =
    "The determinant's products are 128 bits wide but counted like the 64-bit ones; the store "
    "of DCMS is not counted.";

std::vector<loop_cost> build() {
    using lnt::loop;
    // ---- the kernel loops, in the order of lnt::loop ----
    std::vector<loop_cost> t;
    // ---- S1 ----
    t.push_back(entry(loop::decimate_vertical,
                      {
                          {5, load, "lbu: the element in rows 2i-2 .. 2i+2", view},
                          {5, alu, "addk: r0 + r4, r1 + r3, then the three terms summed in"},
                          {3, bs, "bslli: (r1 + r3) << 2, centre << 2, centre << 1"},
                          {1, store, "shi: the sum into vsum", view},
                          {2, alu, "addik: element offset, vsum offset"},
                          {1, alu, "cmp: against 3 * width"},
                          {1, taken, "bltid: back to the loop head"},
                      }));
    t.push_back(entry(
        loop::decimate_horizontal,
        {
            {5, load, "lhu: vsum at columns x-2 .. x+2 (reflected at the borders)", view},
            {5, alu, "addk: v0 + v4, v1 + v3, then the three terms summed in"},
            {3, bs, "bslli: (v1 + v3) << 2, v2 << 2, v2 << 1"},
            {1, alu, "addik: + 128 (rounding)"},
            {1, bs, "bsrli: >> 8"},
            {1, store, "sb: the decimated value", view},
            {1, alu, "addik: output offset"},
            {1, alu, "cmp: against 3 * width / 2"},
            {1, taken, "bltid: back to the loop head"},
        },
        "The reflected column indices are computed once per output pixel (three trips) and are "
        "not counted."));
    // ---- S2 ----
    t.push_back(entry(loop::roi_sum, {
                                         {3, load, "lbu: R, G, B", view},
                                         {3, alu, "addk: the three channel sums"},
                                         {1, alu, "addik: pixel offset + 3"},
                                         {1, alu, "cmp: against 3n"},
                                         {1, taken, "bltid: back to the loop head"},
                                     }));
    t.push_back(
        entry(loop::hist_pixel, {
                                    {3, load, "lbu: R, G, B", view},
                                    {3, bs, "bsrl: each channel >> shift"},
                                    {2, bs, "bsll: R << 2(8 - shift), G << (8 - shift)"},
                                    {2, alu, "or: the packed key"},
                                    {2, alu, "addk: the search's start (e = 0, key offset 0)"},
                                    {2, alu, "addik: pixel offset + 3, pixel count + 1"},
                                    {1, alu, "cmp: pixel count against n"},
                                    {1, taken, "bltid: back to the loop head"},
                                }));
    t.push_back(entry(loop::hist_probe,
                      {
                          {1, load, "lhu: keys[e]", view},
                          {1, alu, "cmp: keys[e] against the key"},
                          {1, not_taken, "beqi: not this key (falls through)"},
                          {1, alu, "addik: e + 1"},
                          {1, alu, "cmp: e against depth"},
                          {1, taken_no_slot,
                           "blti: next entry (every instruction of the search "
                           "feeds one of its branches: no delay-slot filler)"},
                      },
                      "A search's last probe leaves through one of its two branches (counted in "
                      "hist_found or hist_new), so this counts one branch too many a pixel."));
    t.push_back(entry(loop::hist_found, {
                                            {1, taken, "beqi: the key matched (out of the search)"},
                                            {1, load, "lhu: counts[e]", view},
                                            {1, alu, "addik: + 1"},
                                            {1, store, "sh: counts[e]", view},
                                        }));
    t.push_back(
        entry(loop::hist_new,
              {
                  {1, not_taken, "bltid: e reached depth (falls through, out of the search)"},
                  {1, store, "sh: keys[depth] = key", view},
                  {1, alu, "addik: the count 1"},
                  {1, store, "sh: counts[depth] = 1", view},
                  {1, alu, "addik: depth + 1"},
              }));
    // ---- S3 ----
    t.push_back(entry(loop::roi_var,
                      {
                          {1, load, "lbu: the byte", view},
                          {1, alu, "rsubk: d = byte - its channel's mean"},
                          {1, mul, "mul: d * d"},
                          {2, alu, "add, addc: the channel's 64-bit sum"},
                          {2, alu, "addik: byte offset, channel index"},
                          {1, alu, "cmp: against 3n"},
                          {1, taken, "bltid: back to the loop head"},
                      },
                      "One loop over the 3n bytes, the channel's sum picked by index; unrolled "
                      "by channel, the loop control would be a third of this."));
    t.push_back(entry(loop::shift_stats, {
                                             {6, bs,
                                              "bsra: mean and variance of each channel >> "
                                              "shift"},
                                             {2, alu, "addik: the two results' addresses"},
                                         }));
    // ---- S4 ----
    t.push_back(entry(loop::init_centroid,
                      {
                          {3, store, "swi: c[i] = (v, v, v) (LMB)"},
                          {3, alu, "rsubk: v - mu'[c], per channel"},
                          {6, alu, "abs of the three differences, 2 ops each"},
                          {2, alu, "addk: the L1 distance"},
                          {1, not_taken, "bgei: not nearer than the best so far (falls through)"},
                          {1, taken, "bltid: next centroid"},
                      },
                      "Not counted: v itself (K and the levels are constants of a firmware "
                      "build, so v is a constant per i), the compare before the branch, and "
                      "replacing the nearest centroid by mu' after the loop."));
    // ---- S5 ----
    t.push_back(entry(loop::assign_entry,
                      {
                          {1, load, "lhu: the key", view},
                          {2, bs, "bsrl: key >> 2(8 - shift), key >> (8 - shift)"},
                          {2, alu, "andi: G and B"},
                          {2, alu, "addk: best = 0, best_d = INT32_MAX (from a register)"},
                          {1, store, "sbi: the entry's cluster (LMB)"},
                          {1, alu, "addik: e + 1"},
                          {1, alu, "cmp: against depth"},
                          {1, taken, "bltid: back to the loop head"},
                      }));
    t.push_back(entry(loop::assign_centroid,
                      {
                          {3, load, "lwi: the centroid's channels (LMB)"},
                          {3, alu, "rsubk: t - c, per channel"},
                          {4, alu, "abs of the three differences: 4 ops (a branch-free abs is 3)"},
                          {2, alu, "addk: the L1 distance"},
                          {1, alu, "cmp: against best_d"},
                          {1, not_taken, "bgei: not nearer (falls through)"},
                      },
                      "The loop over the K centroids is unrolled (K is a constant of a firmware "
                      "build): no branch of its own. A nearer centroid's two moves are not "
                      "counted."));
    t.push_back(entry(loop::accumulate_entry,
                      {
                          {2, load, "lhu: the key and the count", view},
                          {1, load, "lbui: the entry's cluster (LMB)"},
                          {4, load, "lwi: the cluster's weight and three sums (LMB)"},
                          {3, mul, "mul: count * channel"},
                          {4, alu, "addk: the count and the products into them"},
                          {4, store, "swi: weight and sums back (LMB)"},
                          {1, alu, "addik: e + 1"},
                          {1, alu, "cmp: against depth"},
                          {1, taken, "bltid: back to the loop head"},
                      },
                      "Sums in 32 bits (at most 2^13 pixels of values below 2^8 fit). Not "
                      "counted: unpacking the key again, the cluster's address."));
    t.push_back(
        entry(loop::update_cluster, {
                                        {4, load, "lwi: the cluster's weight and three sums (LMB)"},
                                        {1, not_taken, "beqi: weight 0 (falls through)"},
                                        {1, bs, "bsrai: weight >> 1"},
                                        {3, alu, "addk: each sum + weight / 2 (rounding)"},
                                        {3, div, "idiv: each rounded sum / weight"},
                                        {3, alu, "cmp: new against old, per channel"},
                                        {3, alu, "or: changed |= new != old"},
                                        {3, store, "swi: the new centroid (LMB)"},
                                        {1, alu, "addik: cluster index"},
                                        {1, taken, "bltid: next cluster"},
                                    }));
    // ---- S6 ----
    t.push_back(entry(loop::cms_entry,
                      {
                          {2, load, "lhu: the key and the count", view},
                          {2, bs, "bsrl: unpack R and G"},
                          {2, alu, "andi: G and B"},
                          {1, load, "lbui: the entry's cluster (LMB)"},
                          {3, alu, "rsubk: d = t - centroid, per channel"},
                          {6, mul, "mul: d_a * d_b for the six unique pairs"},
                          {6, mul, "mul: each by the count"},
                          {12, load, "lwi: the cluster's six 64-bit sums (LMB)"},
                          {12, alu, "add, addc: the six 64-bit accumulates"},
                          {12, store, "swi: the six sums back (LMB)"},
                          {3, alu, "addk: address arithmetic (the cluster's CMS and centroid)"},
                          {1, alu, "addik: e + 1"},
                          {1, alu, "cmp: against depth"},
                          {1, taken, "bltid: back to the loop head"},
                      },
                      "Not counted: loading the entry's centroid (3 lwi)."));
    // ---- S7 ----
    t.push_back(entry(loop::invert_model, inverse_sequence(), inverse_note));
    // ---- S8 ----
    t.push_back(entry(loop::slot_scan, {
                                           {1, load, "lbui: the slot's used flag (LMB)"},
                                           {1, not_taken, "beqi: the flag test (falls through)"},
                                           {2, alu, "addik: slot index, slot address"},
                                           {1, alu, "cmp: against N"},
                                           {1, taken, "bltid: next slot"},
                                       }));
    t.push_back(entry(
        loop::match_test,
        {
            {24, load, "lwi: both models' CMS, 6 x 64-bit each (LMB)"},
            {160, mul,
             "mul, mulhu: about 40 products of 64-bit operands in software (S = CMS_l W_t + "
             "CMS_t W_l: 12; adj(S): 12; det(S): 3; the quadratic form: 12), 4 each"},
            {240, alu, "add, addc: those products' partial sums, 6 each"},
            {30, alu,
             "rsubk, addk, addc: S's sums, the minors' differences, mu_l - mu_t, the "
             "form's sums, the comparison"},
            {8, store, "swi: partial results spilled (LMB)"},
            {3, taken, "brlid, rtsd: the routine's call and return; the verdict"},
            {2, not_taken, "bgei: the overflow check and the verdict (fall through)"},
        },
        "adj(S) and the form are 128 bits wide but counted like 64-bit products; the threshold "
        "products of the comparison are not counted."));
    t.push_back(entry(loop::update_model,
                      {
                          {12, load, "lwi: the two models' mu and W, the CMS words (LMB)"},
                          {6, mul, "mul: mu_l W_l and mu_t W_t, per channel"},
                          {3, div, "idiv: the weighted means"},
                          {30, alu, "add, addc, addk: W's sum, rounding, the CMS sums (64-bit)"},
                          {12, store, "swi: the slot's new mu, W and CMS (LMB)"},
                          {1, not_taken, "bgti: W over the cap? (falls through when not)"},
                          {2, taken, "brlid, rtsd: the routine's call and return"},
                      },
                      "mu * W in 32 bits (mu < 2^8, W <= 2^24 after the cap)."));
    t.push_back(entry(loop::halve_model,
                      {
                          {7, load, "lwi: W and the six CMS entries (LMB)"},
                          {7, bs, "bsrai: each >> 1"},
                          {14, alu, "src, or, addk: the 64-bit halves' carries and addresses"},
                          {7, store, "swi: back (LMB)"},
                          {1, taken, "bgti: W still over the cap (back to the loop head)"},
                      },
                      "64-bit entries counted as one word each for the loads and stores."));
    t.push_back(entry(loop::refresh_inverse, inverse_sequence(), inverse_note));
    // ---- S9 ----
    t.push_back(
        entry(loop::ground_pixel, {
                                      {3, load, "lbu: R, G, B", view},
                                      {3, bs, "bsrl: >> shift"},
                                      {3, alu, "rsubk: - mu'"},
                                      {3, mul, "mul: d * d"},
                                      {3, alu, "cmp: against var'"},
                                      {3, not_taken, "bgti: within the variance (falls through)"},
                                      {1, alu, "or: the non-ground flag"},
                                      {1, alu, "addk: the row sum + the flag"},
                                      {1, alu, "addik: pixel offset + 3"},
                                      {1, alu, "cmp: against 3 * cols"},
                                      {1, taken, "bltid: back to the loop head"},
                                  }));
    t.push_back(
        entry(loop::horizon_row,
              {
                  {1, load, "lwi: S[r] (S[r-1] is the previous trip's, in a register)", view},
                  {1, alu, "rsubk: d = S[r-1] - S[r]"},
                  {1, alu, "cmp: against the best drop"},
                  {1, not_taken, "bgei: not a larger drop (falls through)"},
                  {1, alu, "addik: r + 1"},
                  {1, alu, "cmp: against the rows"},
                  {1, taken, "bltid: back to the loop head"},
                  {1, alu, "addk: S[r-1] = S[r] for the next trip (in the delay slot)"},
              },
              "A new best drop's two moves are not counted."));
    // ---- S10 ----
    t.push_back(entry(loop::score_pixel,
                      {
                          {3, load, "lbu: R, G, B", view},
                          {3, bs, "bsrl: >> shift"},
                          {1, store, "sb: the mask byte (255 or 0)", view},
                          {2, alu, "addik: pixel and mask offsets"},
                          {1, alu, "cmp: against the width"},
                          {1, taken, "bltid: back to the loop head"},
                      },
                      "The model loop's setup and the 255/0 select are not counted."));
    t.push_back(entry(loop::score_model,
                      {
                          {12, load, "lwi: the model's six 64-bit ACMS entries (LMB)"},
                          {3, alu, "rsubk: d = p - mu"},
                          {36, mul,
                           "mul, mulhu: the form's 9 products, 64-bit in software, 4 "
                           "each"},
                          {32, alu, "add, addc: the form's 8 sums, 64-bit in software, 4 each"},
                          {5, alu, "cmp, addc: q W against th DCMS (128-bit)"},
                          {1, not_taken, "bgei: not accepted (falls through)"},
                          {1, taken, "bltid: next model"},
                      },
                      "The products q W and th DCMS of the comparison are not counted."));
    if (t.size() != lnt::loop_count) throw std::logic_error("kernel loop table incomplete");
    for (std::size_t i = 0; i < t.size(); ++i)
        if (std::string(t[i].name) != lnt::loop_infos[i].name)
            throw std::logic_error(std::string("kernel loop table out of order at ") + t[i].name);

    // ---- the HAL's and the firmware's loops, in the order of firmware_loop ----
    const auto firmware = [&t](firmware_loop f, const char* name, const char* trip,
                               std::vector<insn> sequence, const char* note = "") {
        if (t.size() != lnt::loop_count + static_cast<std::size_t>(f))
            throw std::logic_error(std::string("firmware loop table out of order at ") + name);
        t.push_back(entry(name, 0, trip, std::move(sequence), note));
    };
    firmware(firmware_loop::copy_element, "copy_element",
             "one element of a copy loop: a firmware word copy, a HAL block move",
             {
                 {1, load, "lwi (lbu, lhu): the element", view},
                 {1, store, "swi (sb, sh): the element", view},
                 {1, alu, "addik: offset"},
                 {1, alu, "cmp: against the length"},
                 {1, taken, "bneid: back to the loop head"},
             },
             "The element's load and store are the views' or the HAL's accesses.");
    firmware(firmware_loop::copy_segment, "copy_segment",
             "one segment of a strided copy (a strip row, a block of mask rows)",
             {
                 {1, mul, "mul: segment index * stride"},
                 {5, alu, "addk, addik: source and destination addresses, the count"},
                 {1, alu, "cmp: against the segments"},
                 {1, taken, "bneid: next segment"},
             });
    firmware(firmware_loop::lut_word, "lut_word",
             "one 32-bit word of the LUT's serialisation or deserialisation",
             {
                 {1, bs, "bsrai: the high half of a 64-bit value"},
                 {1, alu, "addk: the word (a move for 32-bit values)"},
                 {1, store, "swi: the word", view},
                 {1, alu, "addik: word offset"},
                 {1, alu, "cmp: against the words"},
                 {1, taken, "bneid: next word"},
             },
             "Every word is counted with the shift a 64-bit value's high half needs.");
    firmware(firmware_loop::poll_round, "poll_round", "one round of poll32",
             {
                 {1, load, "lwi: the register (M_AXI_DP, the HAL's access)", view},
                 {1, alu, "andi: the mask"},
                 {1, alu, "cmp: against the value wanted"},
                 {1, taken_no_slot,
                  "bnei: poll again (nothing independent of it for a delay "
                  "slot)"},
             });
    firmware(firmware_loop::irq_context, "irq_context",
             "an interrupt handler's prologue and epilogue (variants/common/bsp.cpp sleep_on)",
             {
                 {17, store,
                  "swi: r3-r12, r14-r18 and MSR, the registers mb-gcc's interrupt_handler "
                  "attribute saves"},
                 {17, load, "lwi: the same, restored"},
                 {4, alu, "addik r1 twice: the stack frame; mfs, mts: MSR"},
                 {1, taken, "rtid r14, 0: return from the interrupt"},
             },
             "The jump to the vector (0x10) is the PU's irq_entry_cycles.");
    firmware(firmware_loop::irq_dispatch, "irq_dispatch",
             "one pending source of the interrupt controller in the handler",
             {
                 {2, alu, "andi, bsrli-free bit test of IPR"},
                 {1, not_taken, "beqi: the bit is set"},
                 {1, load, "lwi: the source's handler from the vector table"},
                 {2, alu, "argument and return address"},
                 {2, taken, "brald: the handler; rtsd back"},
             },
             "The clear at the device and the IAR write are the HAL's AXI accesses.");
    if (t.size() != lnt::loop_count + firmware_loop_count)
        throw std::logic_error("firmware loop table incomplete");
    return t;
}

} // namespace

const std::vector<loop_cost>& loop_costs() {
    static const std::vector<loop_cost> table = build();
    return table;
}

} // namespace lnt::models
