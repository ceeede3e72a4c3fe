#include "models/microblaze/loop_costs.hpp"

#include "lnt/lut_words.hpp"

#include <array>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

namespace lnt::models {
namespace {

constexpr op load = op::load, store = op::store;
constexpr bool view = true;

// A loop's measurement (scripts/microblaze-calibrate.py) for one option set: executed
// instructions by class (instructions.hpp's order) per trip, view accesses included, and per
// report (a kernel loop's). A term of several loops is measured as one: its first loop holds it
// (hist_pixel's trips are hist_found's and hist_new's, whose terms hold it), the others are all
// zeros.
struct measurement {
    const char* options;
    const char* loop;
    const char* term; // the loop-costs.csv term
    std::array<uint32_t, op_count> per_trip, per_report;
};

#define LNT_OPTION_SET(...) {__VA_ARGS__},
#define LNT_MIX(...)
const option_set measured_sets[] = {
#include "models/microblaze/calibration/measured-mixes.inc"
};
#undef LNT_OPTION_SET
#undef LNT_MIX
#define LNT_OPTION_SET(...)
#define LNT_MIX(...) {__VA_ARGS__},
const measurement measurements[] = {
#include "models/microblaze/calibration/measured-mixes.inc"
};
#undef LNT_OPTION_SET
#undef LNT_MIX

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

const measurement& measurement_of(const option_set& set, const char* loop) {
    for (const measurement& candidate : measurements)
        if (std::string(candidate.options) == set.name && std::string(candidate.loop) == loop)
            return candidate;
    throw std::logic_error(std::string("no measurement of loop ") + loop + " in option set " +
                           set.name);
}

// A loop's entry from its measurement: the sequence is the view accesses listed, then per
// class what the measurement has besides them (and besides `also_in_term`, the accesses of the
// term's other loops). A note says what the firmware set's code does; another set's entry says
// that its flags change it where they apply.
loop_cost from_measurement(const option_set& set, const char* name, int stage, const char* trip,
                           std::vector<insn> views, const std::string& where, const char* note,
                           const std::vector<insn>& also_in_term = {}) {
    const measurement& m = measurement_of(set, name);
    const bool firmware_set = std::string(set.name) == measured_sets[0].name;
    loop_cost c{name,
                stage,
                trip,
                std::move(views),
                std::string("measured: ") + LNT_MEASURED_COMPILER + " " + set.flags + "; " + where +
                    "; loop-costs.csv options " + set.name + ", term " + m.term,
                firmware_set ? note
                             : std::string("Option set ") + set.name + " (" + set.description +
                                   "): the firmware set's code as its flags change it. " + note,
                {},
                {}};
    std::array<int64_t, op_count> rest{};
    bool held = false; // the term's instructions are this loop's
    for (std::size_t k = 0; k < op_count; ++k) {
        rest[k] = m.per_trip[k];
        held = held || m.per_trip[k] != 0;
        c.per_report.n[k] = m.per_report[k];
    }
    if (held) {
        for (const std::vector<insn>* listed : {&std::as_const(c.sequence), &also_in_term})
            for (const insn& i : *listed) rest[static_cast<std::size_t>(i.cls)] -= i.count;
        for (std::size_t k = 0; k < op_count; ++k) {
            if (rest[k] < 0)
                throw std::logic_error(std::string(name) +
                                       ": fewer measured instructions than view accesses");
            if (rest[k] > 0)
                c.sequence.push_back({uint32_t(rest[k]), static_cast<op>(k), compiled_line[k]});
        }
    }
    for (const insn& i : c.sequence)
        if (!i.via_view) c.mix.n[static_cast<std::size_t>(i.cls)] += i.count;
    return c;
}

std::vector<loop_cost> build(const option_set& set) {
    using lnt::loop;
    // ---- the kernel loops, in the order of lnt::loop ----
    const std::string frames = LNT_MEASURED_FRAMES;
    const auto measured = [&](lnt::loop id, std::vector<insn> views, const char* note,
                              const std::vector<insn>& also_in_term = {}) {
        const lnt::loop_info& info = lnt::info(id);
        return from_measurement(set, info.name, info.stage, info.trip, std::move(views), frames,
                                note, also_in_term);
    };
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
    // Measured on models/microblaze/calibration/hal.cpp, the firmware's routines as its C++
    // would be (accesses through views, or the HAL's M_AXI_DP accesses, charged by those).
    const std::string hal = "models/microblaze/calibration/hal.cpp's calls";
    const auto firmware = [&](firmware_loop f, const char* name, const char* trip,
                              std::vector<insn> views, const std::string& where, const char* note) {
        if (t.size() != lnt::loop_count + static_cast<std::size_t>(f))
            throw std::logic_error(std::string("firmware loop table out of order at ") + name);
        t.push_back(from_measurement(set, name, 0, trip, std::move(views), where, note));
    };
    firmware(firmware_loop::copy_element, "copy_element",
             "one element of a copy loop: a firmware word copy, a HAL block move",
             {{1, load, "lw: the element", view}, {1, store, "sw: the element", view}}, hal,
             "A word copy between local buffers whose overlap mb-gcc cannot rule out (so no "
             "memcpy): lw, sw, the offset's addik, xor with the end, bnei back (its delay slot "
             "unfilled).");
    firmware(firmware_loop::copy_segment, "copy_segment",
             "one segment of a strided copy (a strip row, a block of mask rows)", {}, hal,
             "Per segment: the segment's addresses (bslli, addk), the inner loop's entry test "
             "and its last trip falling through, the outer loop's counter and branch (delay slot "
             "filled); the words are copy_element's.");
    firmware(firmware_loop::clear_block, "clear_block",
             "16 bytes of a clear (the mask rows above the horizon): a trip of memset's loop",
             {{clear_block_words, store, "swi: the four words", view}}, hal,
             "A clear of local memory compiles to newlib's memset: its main loop stores 16 bytes "
             "a trip (four swi, the last in the delay slot), steps the pointer (addik), compares "
             "it with the end (xor) and branches back (bneid). Its set-up and return are the "
             "call's, as a copy's, not charged.");
    firmware(firmware_loop::clear_word, "clear_word",
             "a word of a clear left over after its 16-byte blocks: a trip of memset's word loop",
             {{1, store, "swi: the word", view}}, hal,
             "memset's word loop after the blocks: the pointer's addik, xor with the end, bneid "
             "back with the store in its delay slot.");
    constexpr uint32_t slot_words = lnt::lut_slot_words;
    firmware(firmware_loop::lut_store_slot, "lut_store_slot",
             "one slot of the LUT stored to local memory (lut_words.hpp's 34 words)",
             {{slot_words, store, "swi: the slot's words in local memory", view}}, hal,
             "store_lut's slot: each field loaded from the working copy (lwi) and stored as its "
             "word, the 64-bit values as pairs, the field loops' and the slot loop's control.");
    firmware(firmware_loop::lut_load_slot, "lut_load_slot",
             "one slot of the LUT loaded from local memory (lut_words.hpp's 34 words)",
             {{slot_words, load, "lwi: the slot's words in local memory", view}}, hal,
             "load_lut's slot: each word loaded and stored into its field of the working copy "
             "(swi), the 64-bit values as pairs, the field loops' and the slot loop's control.");
    firmware(firmware_loop::poll_round, "poll_round", "one round of poll32",
             {{1, load, "lwi: the register (M_AXI_DP, the HAL's access)", view}},
             hal + " and poll32's loop in the linked ELF (a round that is not the last cannot "
                   "run in user mode)",
             "lwi, and with the mask, xor with the value wanted, bnei back (nothing for its "
             "delay slot); the last round's bnei falls through instead.");
    firmware(firmware_loop::irq_context, "irq_context",
             "an interrupt handler's prologue and epilogue (variants/common/bsp.cpp sleep_on)",
             {{1, load, "lwi: IPR (the HAL's M_AXI_DP access)", view},
              {1, store, "swi: IAR (the HAL's M_AXI_DP access)", view}},
             "lnt_interrupt_handler counted in the linked ELF (rtid and the MSR restore are "
             "privileged: it cannot run in user mode), the dispatch's fixed part in " +
                 hal,
             "mb-gcc's interrupt_handler saves and restores r1, r3-r12, r15, r17, r18 and MSR "
             "(15 stores, 15 loads, mfs, mts), calls the dispatch (brlid) and returns with rtid; "
             "the dispatch loads the controller's address and the source count and runs the "
             "source loop's set-up and exit. The jump to the vector (0x10) is the PU's "
             "irq_entry_cycles.");
    firmware(firmware_loop::irq_dispatch, "irq_dispatch",
             "one pending source of the interrupt controller in the handler",
             {{1, store, "swi: the clear at the device (the HAL's M_AXI_DP access)", view}}, hal,
             "A pending source's trip of the dispatch loop over the PU's sources: its mask loaded "
             "and tested against IPR, its device register's address and value loaded, the "
             "store, the loop's control.");
    firmware(firmware_loop::irq_source_scan, "irq_source_scan",
             "one source of the interrupt controller that is not pending, in the handler", {}, hal,
             "A source's trip of the dispatch loop when its input is not pending: its mask "
             "loaded, the and with IPR and the branch past the clear (no delay slot), the "
             "table's pointer stepped, the xor with the end and the branch back.");
    if (t.size() != lnt::loop_count + firmware_loop_count)
        throw std::logic_error("firmware loop table incomplete");
    return t;
}

} // namespace

const std::vector<option_set>& option_sets() {
    static const std::vector<option_set> sets(std::begin(measured_sets), std::end(measured_sets));
    return sets;
}

const std::vector<loop_cost>& loop_costs(const std::string& option_set_name) {
    static const std::vector<std::vector<loop_cost>> tables = [] {
        std::vector<std::vector<loop_cost>> all;
        for (const option_set& set : measured_sets) all.push_back(build(set));
        return all;
    }();
    for (std::size_t i = 0; i < tables.size(); ++i)
        if (option_set_name == measured_sets[i].name) return tables[i];
    std::string known;
    for (const option_set& set : measured_sets)
        known += std::string(known.empty() ? "" : ", ") + set.name;
    throw std::invalid_argument("no measured MicroBlaze option set '" + option_set_name +
                                "' (measured: " + known + ")");
}

const std::vector<loop_cost>& loop_costs() {
    return loop_costs(measured_sets[0].name);
}

} // namespace lnt::models
