#include "models/microblaze/loop_costs.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <utility>

namespace lnt::models {
namespace {

constexpr const char* estimate =
    "estimate: the code mb-gcc -O2 is assumed to emit for the firmware's C++, not compiled code";

constexpr op alu = op::alu, load = op::load, store = op::store, mul = op::mul, bs = op::bshift,
             taken = op::branch_taken, not_taken = op::branch_not_taken,
             taken_no_slot = op::branch_taken_unfilled;
constexpr bool view = true;

// A kernel loop's measurement (scripts/microblaze-calibrate.py, firmware option set): executed
// instructions by class (instructions.hpp's order) per trip, view accesses included, and per
// report. A term of several loops is measured as one: its first loop holds it (hist_pixel's
// trips are hist_found's and hist_new's, whose terms hold it), the others are all zeros.
struct measurement {
    const char* loop;
    const char* term; // the loop-costs.csv term
    std::array<uint32_t, op_count> per_trip, per_report;
};
const measurement measurements[] = {
#include "models/microblaze/calibration/measured-mixes.inc"
};

// The sequence's line for a class's instructions of the compiled trip besides its view accesses.
constexpr const char* compiled_line[op_count] = {
    "alu: add, addk, addik, rsub, xor, cmp, move, imm ... the compiled trip executes",
    "load: lw, lwi, lbu, lhu ... to locals (stack, spilled values, arrays on the LMB)",
    "store: sw, swi, sb, sh ... to locals",
    "mul: mul, muli, mulh, mulhu",
    "bshift: bsrl, bsra, bsll and their immediate forms",
    "div: idiv",
    "taken branches with a delay slot (b*d, brlid, rtsd)",
    "taken branches without one (b* without d, bri)",
    "conditional branches falling through",
    "put",
    "get",
};

loop_cost measured(lnt::loop id, std::vector<insn> views, const char* note,
                   const std::vector<insn>& also_in_term = {}) {
    const lnt::loop_info& info = lnt::info(id);
    const measurement* m = nullptr;
    for (const measurement& candidate : measurements)
        if (std::string(candidate.loop) == info.name) m = &candidate;
    if (!m) throw std::logic_error(std::string("no measurement of kernel loop ") + info.name);
    loop_cost c{info.name,
                info.stage,
                info.trip,
                std::move(views),
                std::string("measured: ") + LNT_MEASURED_PROVENANCE +
                    "; loop-costs.csv options firmware, term " + m->term,
                note,
                {},
                {}};
    std::array<int64_t, op_count> rest{};
    bool held = false; // the term's instructions are this loop's
    for (std::size_t k = 0; k < op_count; ++k) {
        rest[k] = m->per_trip[k];
        held = held || m->per_trip[k] != 0;
        c.per_report.n[k] = m->per_report[k];
    }
    if (held) {
        for (const std::vector<insn>* listed : {&std::as_const(c.sequence), &also_in_term})
            for (const insn& i : *listed) rest[static_cast<std::size_t>(i.cls)] -= i.count;
        for (std::size_t k = 0; k < op_count; ++k) {
            if (rest[k] < 0)
                throw std::logic_error(std::string(info.name) +
                                       ": fewer measured instructions than view accesses");
            if (rest[k] > 0)
                c.sequence.push_back({uint32_t(rest[k]), static_cast<op>(k), compiled_line[k]});
        }
    }
    for (const insn& i : c.sequence)
        if (!i.via_view) c.mix.n[static_cast<std::size_t>(i.cls)] += i.count;
    return c;
}

loop_cost entry(const char* name, int stage, const char* trip, std::vector<insn> sequence,
                const char* note) {
    loop_cost c{name, stage, trip, std::move(sequence), estimate, note, {}, {}};
    for (const insn& i : c.sequence)
        if (!i.via_view) c.mix.n[static_cast<std::size_t>(i.cls)] += i.count;
    return c;
}

std::vector<loop_cost> build() {
    using lnt::loop;
    // ---- the kernel loops, in the order of lnt::loop ----
    std::vector<loop_cost> t;
    const insn pixel_loads{3, load, "lbu: R, G, B", view};
    // ---- S1 ----
    t.push_back(measured(loop::decimate_vertical,
                         {{5, load, "lbu: the element in rows 2i-2 .. 2i+2", view},
                          {1, store, "sh: the sum into vsum", view}},
                         "The compiled loop is the sequence one would write: the five row pointers "
                         "and vsum stay in registers; per element the five loads, the taps' shifts "
                         "and adds, the store, the index and the loop branch."));
    t.push_back(
        measured(loop::decimate_horizontal,
                 {{5, load, "lhu: vsum at columns x-2 .. x+2", view},
                  {1, store, "sb: the decimated value", view}},
                 "Per output pixel (three trips) the compiled code computes the four reflected "
                 "column indices (clamp101: compares and branches) and their offsets (muli), and "
                 "reloads the loop bound from the stack; a third of that is in each trip."));
    // ---- S2 ----
    t.push_back(measured(loop::roi_sum, {pixel_loads},
                         "mb-gcc -O2 does not unroll the channel loop and keeps the three sums in "
                         "their stack array (a[c]): per channel a lwi and a swi of the sum besides "
                         "the byte's load, the channel index and its test (xori, bneid)."));
    t.push_back(measured(
        loop::hist_pixel, {pixel_loads},
        "A pixel's instructions depend on its path, so they are measured with it: in hist_found "
        "and hist_new (this loop's trips are their sum). Its three loads are its view's."));
    t.push_back(measured(loop::hist_probe, {{1, load, "lhu: keys[e]", view}},
                         "Per key compared: the key's load, the compare, the loop test and the "
                         "mismatch branch (one taken, one falling through), the index step."));
    t.push_back(measured(
        loop::hist_found, {{1, load, "lhu: counts[e]", view}, {1, store, "sh: counts[e]", view}},
        "A pixel whose key is found: the key packing (shifts by the key bits, ors), the search's "
        "set-up and exit, the count's increment, the probes' 64-bit sum (add, addc) and the pixel "
        "loop's control; the pixel's own three view loads are hist_pixel's.",
        {pixel_loads}));
    t.push_back(measured(
        loop::hist_new,
        {{1, store, "sh: keys[depth] = key", view}, {1, store, "sh: counts[depth] = 1", view}},
        "A pixel whose key is new: as hist_found's, with the append (key and count stored, the "
        "depth stepped) instead of the increment.",
        {pixel_loads}));
    // ---- S3 ----
    t.push_back(measured(
        loop::roi_var, {{1, load, "lbu: the byte", view}},
        "Per byte: the difference, its 64-bit square (mul, mulh) and the channel's 64-bit sum "
        "(add, addc) kept in a stack array (lwi, swi), the channel loop's control as roi_sum's."));
    t.push_back(measured(loop::shift_stats, {},
                         "One trip a call: the measurement is the whole call (the six shifts, the "
                         "results' stores, the call and its frame)."));
    // ---- S4 ----
    t.push_back(measured(loop::init_centroid, {},
                         "Each centroid's grey level (2 top i + K - 1) / (2 (K - 1)) is a software "
                         "division (__divsi3: the firmware's PU has no divider), then the L1 "
                         "distance (branch-free absolute values: bsrai, xor, rsubk), the stores of "
                         "c[i] and the compare with the best."));
    // ---- S5 ----
    t.push_back(measured(loop::assign_entry, {{1, load, "lhu: the key", view}},
                         "Per entry: the key's load and unpacking, the search's set-up, the "
                         "cluster stored into the assignment vector, the entry loop's control."));
    t.push_back(measured(loop::assign_centroid, {},
                         "The centroid loop is not unrolled (K is a run parameter): per centroid "
                         "its three channels loaded, the three differences and their absolute "
                         "values, the compare with the best and its branch."));
    t.push_back(measured(loop::accumulate_entry, {{2, load, "lhu: the key and the count", view}},
                         "The sums and weights are 64-bit (int64_t): per entry the three products "
                         "count * channel in 64 bits (mul, mulh and cross terms), add/addc pairs, "
                         "the cluster's sums loaded and stored."));
    t.push_back(
        measured(loop::update_cluster, {},
                 "Per cluster three 64-bit divisions by the weight: __divdi3 calls (libgcc; their "
                 "loop runs by the operands' size, so the mean is charged), the rounding's 64-bit "
                 "shift by one (srl/sra), the changed flag, the centroid's stores."));
    // ---- S6 ----
    t.push_back(measured(loop::cms_entry, {{2, load, "lhu: the key and the count", view}},
                         "The six products are the kernel's nested a/b loop, not unrolled, with "
                         "d[3] on the stack; each n * d[a] * d[b] is two 64-bit products inline "
                         "(mul, mulhu: multiply-high), each sum a 64-bit load, add and store."));
    // ---- S7 ----
    t.push_back(
        measured(loop::invert_model, {},
                 "adjugate's twelve 64-bit products and the determinant's three 128-bit ones "
                 "(int128.hpp: 32 x 32-bit pieces, mul and mulhu, and the carries); the 128-bit "
                 "temporaries live on the stack (most of the loads and stores)."));
    // ---- S8 ----
    t.push_back(measured(loop::slot_scan, {},
                         "Per slot visited: the used flag's load and test, the search's control; "
                         "the mean over the searches, which differ in set-up (match search, "
                         "empty-slot search, a round of the replacement)."));
    t.push_back(measured(loop::match_test, {},
                         "models_match: S's six entries (64-bit products), adj(S) and det(S) in "
                         "128 bits, the quadratic form and mul_overflow's check (int128.hpp: 32 x "
                         "32-bit pieces, the temporaries spilled to the stack)."));
    t.push_back(measured(loop::update_model, {},
                         "The three weighted means (64-bit products, __divdi3), the CMS sums, and "
                         "the refresh of the slot's inverse (refresh_inverse: always as many "
                         "trips, so measured together and charged here)."));
    t.push_back(measured(loop::halve_model, {},
                         "W and the six CMS entries halved: each a 64-bit shift by one in "
                         "single-bit steps (srl, sra and the carried bit)."));
    t.push_back(measured(loop::refresh_inverse, {},
                         "Counted in update_model: every update refreshes the inverse once, so the "
                         "calibration cannot tell the two apart."));
    // ---- S9 ----
    t.push_back(measured(
        loop::ground_pixel, {pixel_loads},
        "Per pixel the three channels' shift, difference, square and compare, left at the first "
        "channel out of the variance (ground && ...): the mean over the paths is charged."));
    t.push_back(measured(loop::horizon_row, {{1, load, "lwi: S[r]", view}},
                         "The drop is 64-bit (int64_t): the subtraction and the compare with the "
                         "best in both words, the best's update, the loop's control."));
    // ---- S10 ----
    t.push_back(measured(loop::score_pixel,
                         {pixel_loads, {1, store, "sb: the mask byte (255 or 0)", view}},
                         "Per pixel: the three loads and shifts, the colour stored to the stack "
                         "for pixel_navigable (a call: its prologue and epilogue, the models' "
                         "vector reloaded), the 64-bit tests sum, the mask byte."));
    t.push_back(measured(
        loop::score_model, {},
        "Per model tested: the form's nine 128-bit products (int128.hpp: 32 x 32-bit pieces, mul "
        "and mulhu), q W and mul_overflow's check of th DCMS; mb-gcc keeps the 128-bit temporaries "
        "on the stack (over half the instructions are loads and stores)."));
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
