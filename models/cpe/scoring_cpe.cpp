#include "models/cpe/scoring_cpe.hpp"

#include "lnt/lut_words.hpp"
#include "models/common/trace.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace lnt::models::cpe {

namespace {
const char* const port_why = "latency: architecture.md, 1 cycle from a custom unit's port; "
                             "width: estimate, a 32-bit port as dual_port_bram's a.word_bytes";
const char* const own_why = "estimate: one 32-bit word an access, a 1-cycle BRAM";

uint32_t word_at(const unsigned char* p) {
    uint32_t v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
int64_t wide_at(const unsigned char* p) {
    return int64_t(uint64_t(word_at(p)) | uint64_t(word_at(p + 4)) << 32);
}

// Port conflicts during a job: the delays its accesses waited, summed over its ports.
struct delay_meter {
    std::vector<const bram_port*> ports;
    uint64_t before = 0;
    explicit delay_meter(std::initializer_list<const bram_port*> p) : ports(p) { before = now(); }
    uint64_t now() const {
        uint64_t d = 0;
        for (const bram_port* p : ports) d += p->delayed_cycles();
        return d;
    }
    uint64_t waited() const { return now() - before; }
};
} // namespace

scoring_cpe::scoring_cpe(const sc_core::sc_module_name& name, const config::scope& params,
                         const lnt_params& p, memory& ma, memory& mb, memory& k)
    : processing_element(name, params), p_(p), hd_pixels_(counter("hd_pixels")),
      scored_pixels_(counter("scored_pixels")), model_tests_(counter("model_tests")),
      invalid_models_(counter("invalid_models")) {
    hd_modules_ = int(params.get_int(
        "hd_modules", 5, 1, sub_rows,
        "HD row modules, each on a row of the sub-image at once (paper 5.3, Fig. 20(b): five)"));
    score_modules_ = int(params.get_int(
        "score_modules", 5, 1, strip_cols,
        "scoring modules, each on a column of the strip at once (paper 5.3, Fig. 23: five)"));
    divider_cycles_ = unsigned(params.get_int(
        "divider_cycles", 72, 1, 1024,
        "cycles of load_models' sequential divider for a model's bound floor(th DCMS / W): one "
        "quotient bit a cycle over the clamped bound's 70 bits, then sign and clamp (estimate)"));

    const uint64_t sums_bytes = uint64_t(p.dec_height()) * 4;
    const uint64_t lut_bytes = uint64_t(p.n) * lut_slot_words * 4;
    row_sums_ = std::make_unique<unit_bram>(
        "row_sums", params.sub("row_sums"), sums_bytes,
        "row-sum memory in bytes: a 32-bit word for each decimated row");
    lut_ = std::make_unique<unit_bram>(
        "lut", params.sub("lut"), lut_bytes,
        "LUT memory in bytes: lnt.n slots of lnt::lut_slot_words 32-bit words");
    if (row_sums_->size() < sums_bytes)
        throw config::error(params.sub("row_sums").key("size_bytes") + " = " +
                            std::to_string(row_sums_->size()) + ": the row sums need " +
                            std::to_string(sums_bytes) + " bytes");
    if (lut_->size() < lut_bytes)
        throw config::error(params.sub("lut").key("size_bytes") + " = " +
                            std::to_string(lut_->size()) + ": the LUT needs " +
                            std::to_string(lut_bytes) + " bytes");

    // The buffers hold a sub-image or a strip, K a mask strip (checked here, not mid-job).
    const uint64_t sub_bytes = uint64_t(sub_rows) * uint64_t(p.dec_width()) * 3;
    const uint64_t strip_bytes = uint64_t(p.height) * strip_cols * 3;
    const auto check_size = [&](const memory& mem, uint64_t need, const char* what) {
        if (mem.size() < need)
            throw config::error(mem.params().key("size_bytes") + " = " +
                                std::to_string(mem.size()) + ": " + std::string(this->name()) +
                                " needs " + std::to_string(need) + " bytes for " + what);
    };
    check_size(ma, std::max(sub_bytes, strip_bytes), "a sub-image or a strip");
    check_size(mb, std::max(sub_bytes, strip_bytes), "a sub-image or a strip");
    check_size(k, uint64_t(p.height) * strip_cols, "a mask strip");
    buffer_ports_[0] = &add_port("ma", ma, 4, 1, port_why);
    buffer_ports_[1] = &add_port("mb", mb, 4, 1, port_why);
    k_port_ = &add_port("k", k, 4, 1, port_why);
    row_sums_own_ = &add_port("row_sums", *row_sums_, 4, 1, own_why);
    row_sums_port_ = &add_port("row_sums_io", *row_sums_, 4, 1, own_why);
    lut_own_ = &add_port("lut", *lut_, 4, 1, own_why);
    lut_port_ = &add_port("lut_io", *lut_, 4, 1, own_why);

    // Slices: HD module j is 4j .. 4j+3 (D, Q_R, Q_G, Q_B), scoring module j follows them
    // (D, E, L, H). The deque keeps the references valid as slices are added.
    std::vector<std::size_t> idx;
    for (int j = 0; j < hd_modules_; ++j) {
        idx.push_back(add_slice(hd_slices::d_attributes()));
        for (int q = 0; q < 3; ++q) idx.push_back(add_slice(hd_slices::q_attributes()));
    }
    for (int j = 0; j < score_modules_; ++j) {
        idx.push_back(add_slice(score_slices::d_attributes()));
        for (int q = 0; q < 3; ++q) idx.push_back(add_slice(score_slices::m_attributes()));
    }
    std::size_t i = 0;
    for (int j = 0; j < hd_modules_; ++j, i += 4)
        hd_.push_back(
            {&slice(idx[i]), {&slice(idx[i + 1]), &slice(idx[i + 2]), &slice(idx[i + 3])}});
    for (int j = 0; j < score_modules_; ++j, i += 4)
        score_.push_back(
            {&slice(idx[i]), &slice(idx[i + 1]), &slice(idx[i + 2]), &slice(idx[i + 3])});
    // L and H accumulate through P's feedback (Z = P), which needs the P register.
    require_preg("the scoring modules' L and H slices");
}

bram_port& scoring_cpe::buffer_port(int buf, const char* job) {
    if (buf != 0 && buf != 1)
        throw std::invalid_argument(std::string(name()) + ": " + job + " on buffer " +
                                    std::to_string(buf) + " (0 Ma, 1 Mb)");
    return *buffer_ports_[buf];
}

bool scoring_cpe::ground_cached(std::size_t module, uint32_t r, uint32_t g, uint32_t b,
                                uint64_t at) {
    hd_slices& s = hd_[module];
    return ground_memo_.verdict(
        r, g, b,
        [&](uint32_t rs, uint32_t gs, uint32_t bs) {
            return hd_not_ground(s, hd_regs_, rs, gs, bs, at);
        },
        [&] {
            s.d->count(1); // the subtract and the three squares, remembered
            for (auto* q : s.q) q->count(1);
        });
}

bool scoring_cpe::verdict_cached(std::size_t module, uint32_t r, uint32_t g, uint32_t b,
                                 uint64_t first) {
    score_slices& s = score_[module];
    return verdict_memo_.verdict(
        r, g, b,
        [&](uint32_t rs, uint32_t gs, uint32_t bs) {
            // Every model in its slot, all tested (no early exit), navigable when any accepts.
            bool any = false;
            const uint64_t px = four12_lanes(rs, gs, bs);
            for (std::size_t m = 0; m < models_.size(); ++m)
                any = score_model_accepts(s, models_[m], px, first + m * score_slices::ii) || any;
            return any;
        },
        [&] {
            s.d->count(score_slices::ops[0] * models_.size());
            s.e->count(score_slices::ops[1] * models_.size());
            s.l->count(score_slices::ops[2] * models_.size());
            s.h->count(score_slices::ops[3] * models_.size());
        });
}

uint64_t scoring_cpe::row_sums(uint64_t start, int buf, int sub, const rgb3& mu_s,
                               const rgb3& var_s) {
    bram_port& in = buffer_port(buf, "row_sums");
    const int subs = (p_.dec_height() + sub_rows - 1) / sub_rows;
    if (sub < 0 || sub >= subs)
        throw std::invalid_argument(std::string(name()) + ": row_sums of sub-image " +
                                    std::to_string(sub) + ", not 0.." + std::to_string(subs - 1));
    begin_job(start);
    const delay_meter delays{&in, row_sums_own_};
    if (!ground_memo_.renewed() || mu_s != hd_mu_ || var_s != hd_var_) {
        hd_regs_ = hd_registers::load(mu_s, var_s);
        hd_mu_ = mu_s;
        hd_var_ = var_s;
        ground_memo_.renew(p_.shift);
    }
    const int first = sub * sub_rows, rows = std::min(sub_rows, p_.dec_height() - first);
    const uint64_t row_bytes = uint64_t(p_.dec_width()) * 3;
    const uint64_t width = in.width_bytes(), latency = in.latency();
    const uint64_t lD = hd_[0].d->latency(), lQ = hd_[0].q[0]->latency();

    // Each module's reader: the row's bytes in port words, a carry register for a pixel's
    // bytes split over words, the row's count.
    struct module_state {
        uint64_t pos = 0, stop = 0;
        uint64_t last_issue = 0, last_use = 0, next_d = 0, last_d = 0, first_d = 0;
        bool issued = false, begun = false; // begun: the row's first D issued
        uint32_t carry = 0, count = 0;
        unsigned carried = 0;
    };
    std::vector<module_state> st(static_cast<std::size_t>(hd_modules_));
    for (auto& s : st) s.last_use = s.next_d = start;
    uint64_t end = start;
    for (int g = 0; g < rows; g += hd_modules_) {
        const int gm = std::min(hd_modules_, rows - g);
        uint64_t most = 0;
        for (int j = 0; j < gm; ++j) {
            module_state& s = st[std::size_t(j)];
            s.pos = uint64_t(g + j) * row_bytes;
            s.stop = s.pos + row_bytes;
            s.count = 0;
            s.begun = false;
            s.carried = 0;
            s.carry = 0;
            most = std::max(most, in.words(s.pos, row_bytes));
        }
        // One port: the modules take their words in a fixed round robin; a module asks for
        // its next word so that it arrives as the last pixel of its current word issues.
        for (uint64_t w = 0; w < most; ++w) {
            for (int j = 0; j < gm; ++j) {
                module_state& s = st[std::size_t(j)];
                if (s.pos >= s.stop) continue;
                uint64_t ask = std::max(start, s.last_use >= latency ? s.last_use - latency : 0);
                if (s.issued) ask = std::max(ask, s.last_issue + 1);
                const uint64_t issue = in.access(ask);
                s.last_issue = issue;
                s.issued = true;
                const uint64_t ready = issue + latency;
                const uint64_t word_end = std::min(s.stop, (s.pos / width + 1) * width);
                const unsigned char* bytes = in.bytes(s.pos, word_end - s.pos);
                s.last_use = ready;
                for (uint64_t k = 0; k < word_end - s.pos; ++k) {
                    s.carry |= uint32_t(bytes[k]) << (8 * s.carried);
                    if (++s.carried < 3) continue;
                    const uint64_t at = std::max(ready, s.next_d);
                    if (!s.begun) s.first_d = at;
                    s.begun = true;
                    s.count += ground_cached(std::size_t(j), s.carry & 0xff, (s.carry >> 8) & 0xff,
                                             s.carry >> 16, at)
                                   ? 1
                                   : 0;
                    s.next_d = at + 1;
                    s.last_use = s.last_d = at;
                    s.carry = 0;
                    s.carried = 0;
                }
                s.pos = word_end;
            }
        }
        // The counter loads the row's last g at its D issue + lD + lQ; the write takes it
        // on the next edge.
        for (int j = 0; j < gm; ++j) {
            const module_state& s = st[std::size_t(j)];
            const uint64_t at = s.last_d + lD + lQ + 1;
            const uint64_t written = row_sums_own_->write(uint64_t(first + g + j) * 4, s.count, at);
            end = std::max(end, written + 1);
            // The row's span: its D operations, first to last. (The drain to the write
            // overlaps the module's next row, and spans on one track must nest.)
            if (trace::enabled(trace::kind::module))
                module_span("hd" + std::to_string(j), "row " + std::to_string(first + g + j),
                            s.first_d, s.last_d + 1);
        }
    }
    hd_pixels_ += uint64_t(rows) * uint64_t(p_.dec_width());
    note_stall(delays.waited());
    end_job("row_sums", end);
    return end;
}

uint64_t scoring_cpe::horizon(uint64_t start, int rows, int& h) {
    const int capacity = int(row_sums_->size() / 4);
    if (rows < 0 || rows > capacity)
        throw std::invalid_argument(std::string(name()) + ": horizon over " + std::to_string(rows) +
                                    " rows, not 0.." + std::to_string(capacity));
    begin_job(start);
    const delay_meter delays{row_sums_own_};
    bram_port& port = *row_sums_own_;
    h = 0;
    uint64_t end = start;
    if (rows >= 1) {
        // The sums in port words; a sum enters the subtractor when complete (one a cycle),
        // the difference register loads on the next edge, the comparator's on the one after.
        const uint64_t bytes = uint64_t(rows) * 4, width = port.width_bytes();
        uint64_t pos = 0, ask = start, t = 0;
        uint32_t sum = 0;
        unsigned got = 0;
        int r = 0;
        int64_t previous = 0, best_d = 0;
        while (pos < bytes) {
            const uint64_t word_end = std::min(bytes, (pos / width + 1) * width);
            const uint64_t issue = port.access(ask);
            ask = issue + 1;
            const uint64_t ready = issue + port.latency();
            const unsigned char* b = port.bytes(pos, word_end - pos);
            for (uint64_t k = 0; k < word_end - pos; ++k) {
                sum |= uint32_t(b[k]) << (8 * got);
                if (++got < 4) continue;
                t = r == 0 ? ready : std::max(ready, t + 1);
                const int64_t current = sum;
                if (r > 0 && previous - current > best_d) best_d = previous - current, h = r;
                previous = current;
                ++r;
                sum = 0;
                got = 0;
            }
            pos = word_end;
        }
        end = t + 3;
    }
    note_stall(delays.waited());
    end_job("horizon", end);
    return end;
}

uint64_t scoring_cpe::load_models(uint64_t start) {
    begin_job(start);
    const delay_meter delays{lut_own_};
    bram_port& port = *lut_own_;
    const uint64_t slot_bytes = uint64_t(lut_slot_words) * 4;
    // Words 1 .. 21 of a slot: mu (3), W (2), ACMS (12), DCMS (4); CMS is not read.
    const uint64_t model_bytes = (3 + 2 + 12 + 4) * 4;
    models_.clear();
    uint64_t ask = start, last = start, divider_free = start;
    for (int s = 0; s < p_.n; ++s) {
        const uint64_t base = uint64_t(s) * slot_bytes;
        uint64_t ready = port.burst(ask, port.words(base, 4)) + port.latency();
        last = std::max(last, ready);
        ask = ready; // the FSM decides on the used word when its data is there
        if (word_at(port.bytes(base, 4)) == 0) continue;
        const uint64_t issued = port.burst(ask, port.words(base + 4, model_bytes));
        ready = issued + port.latency();
        last = std::max(last, ready);
        ask = issued + 1;
        const unsigned char* w = port.bytes(base + 4, model_bytes);
        score_model m;
        for (std::size_t c = 0; c < 3; ++c) m.mu[c] = int32_t(word_at(w + 4 * c));
        m.w = wide_at(w + 12);
        for (std::size_t i = 0; i < 6; ++i) m.acms.e[i] = wide_at(w + 20 + 8 * i);
        u128 d = 0;
        for (int i = 3; i >= 0; --i) d = (d << 32) | word_at(w + 68 + 4 * i);
        m.dcms = static_cast<i128>(d);
        if (m.w <= 0) {
            ++invalid_models_; // the divider flags a non-positive divisor: the slot is skipped
            continue;
        }
        const uint64_t divided = std::max(ready, divider_free) + divider_cycles_;
        divider_free = divided;
        last = std::max(last, divided);
        models_.push_back(score_registers::load(m, p_.th_score));
    }
    verdict_memo_.renew(p_.shift);
    note_stall(delays.waited());
    end_job("load_models", last + 1);
    return last + 1;
}

uint64_t scoring_cpe::score_strip(uint64_t start, int buf, int y0) {
    bram_port& in = buffer_port(buf, "score_strip");
    if (y0 < 0 || y0 > p_.height)
        throw std::invalid_argument(std::string(name()) + ": score_strip from row " +
                                    std::to_string(y0) + ", not 0.." + std::to_string(p_.height));
    if (!verdict_memo_.renewed())
        throw std::logic_error(std::string(name()) + ": score_strip before load_models");
    begin_job(start);
    bram_port& kp = *k_port_;
    const delay_meter delays{&in, &kp};
    const uint64_t rows = uint64_t(p_.height - y0);
    const uint64_t pixels = rows * strip_cols;
    const uint64_t width = in.width_bytes(), latency = in.latency();
    const uint64_t models = models_.size();
    const uint64_t slot = models ? score_slices::ii : 1; // no model: a pixel a cycle, flag 0
    const uint64_t slots = models ? models : 1;
    const uint64_t verdict = models ? score_.front().verdict_cycles() : 0;

    // The strip's bytes as one stream of port words; pixel x of a row goes to module
    // x mod score_modules. A module holds its next pixel in a register that loads on the
    // edge its current pixel's last slot starts; the word register frees when its last pixel
    // is taken, and the next word is asked for so that it arrives then.
    struct module_state {
        uint64_t last_start = 0, next_slot = 0, first = 0, last_final = 0;
        bool busy = false;
    };
    std::vector<module_state> st(static_cast<std::size_t>(score_modules_));
    for (auto& s : st) s.next_slot = start;
    final_at_.resize(std::max<std::size_t>(final_at_.size(), pixels));
    unsigned char* mask = kp.bytes(uint64_t(y0) * strip_cols, pixels);
    uint64_t pos = 0, ask = start, pixel = 0;
    std::size_t col = 0, module = 0; // of the next pixel
    uint32_t carry = 0;
    unsigned carried = 0;
    while (pos < pixels * 3) {
        const uint64_t word_end = std::min(pixels * 3, (pos / width + 1) * width);
        const uint64_t issue = in.access(ask);
        const uint64_t ready = issue + latency;
        const unsigned char* bytes = in.bytes(pos, word_end - pos);
        uint64_t last_take = ready;
        for (uint64_t k = 0; k < word_end - pos; ++k) {
            carry |= uint32_t(bytes[k]) << (8 * carried);
            if (++carried < 3) continue;
            const std::size_t j = module;
            if (++col == strip_cols)
                col = module = 0;
            else if (++module == std::size_t(score_modules_))
                module = 0;
            module_state& s = st[j];
            const uint64_t take = s.busy ? std::max(ready, s.last_start) : ready;
            const uint64_t first = std::max(take, s.next_slot);
            if (!s.busy) s.first = first;
            s.last_start = first + (slots - 1) * slot;
            s.next_slot = s.last_start + slot;
            s.busy = true;
            last_take = std::max(last_take, take);
            const bool navigable =
                models && verdict_cached(j, carry & 0xff, (carry >> 8) & 0xff, carry >> 16, first);
            mask[pixel] = navigable ? 255 : 0;
            final_at_[pixel] = s.last_final = models ? s.last_start + verdict : first;
            ++pixel;
            carry = 0;
            carried = 0;
        }
        pos = word_end;
        ask = std::max(issue + 1, last_take >= latency ? last_take - latency : 0);
    }
    if (trace::enabled(trace::kind::module))
        for (std::size_t j = 0; j < st.size(); ++j)
            if (st[j].busy)
                module_span("score" + std::to_string(j), "strip from row " + std::to_string(y0),
                            st[j].first, st[j].last_final + 1);
    model_tests_ += pixels * models;
    scored_pixels_ += pixels;

    // K: each port word of a scored row is written the cycle after its pixels' flags are
    // final; the rows above y0 are cleared in the cycles the port has no such write.
    // Writes in the order their words are final (nearly the order they are made: sorted
    // only when not).
    std::vector<uint64_t>& writes = k_writes_;
    writes.clear();
    const uint64_t kwidth = kp.width_bytes();
    for (uint64_t y = 0; y < rows; ++y) {
        const uint64_t row = (uint64_t(y0) + y) * strip_cols;
        for (uint64_t b = row; b < row + strip_cols; b = (b / kwidth + 1) * kwidth) {
            const uint64_t e = std::min(row + strip_cols, (b / kwidth + 1) * kwidth);
            uint64_t at = 0;
            for (uint64_t x = b; x < e; ++x)
                at = std::max(at, final_at_[x - uint64_t(y0) * strip_cols]);
            writes.push_back(at + 1);
        }
    }
    if (!std::is_sorted(writes.begin(), writes.end())) std::sort(writes.begin(), writes.end());
    const uint64_t clear_bytes = uint64_t(y0) * strip_cols;
    std::memset(kp.bytes(0, clear_bytes), 0, clear_bytes);
    uint64_t clears = kp.words(0, clear_bytes), end = start;
    const auto clear_before = [&](uint64_t t) {
        while (clears > 0 && std::max(start, kp.free_cycle()) < t) {
            end = std::max(end, kp.access(std::max(start, kp.free_cycle())) + 1);
            --clears;
        }
    };
    for (const uint64_t at : writes) {
        clear_before(at);
        end = std::max(end, kp.access(at) + 1);
    }
    clear_before(UINT64_MAX);
    note_stall(delays.waited());
    end_job("score_strip", end);
    return end;
}

} // namespace lnt::models::cpe
