#include "models/common/trace.hpp"

#include <cstdio>
#include <stdexcept>

namespace lnt::models::trace {
namespace {

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (const char c : s) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        default:
            if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out += buf;
            } else {
                out += c;
            }
        }
    }
    return out + "\"";
}

// Microseconds with picosecond resolution, printed exactly (no floating-point rounding).
std::string micros(const sc_core::sc_time& t) {
    const auto ps = static_cast<unsigned long long>(t.to_seconds() * 1e12 + 0.5);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%llu.%06llu", ps / 1000000ULL, ps % 1000000ULL);
    return buf;
}

} // namespace

const char* kind_name(kind k) {
    switch (k) {
    case kind::stage:
        return "stage";
    case kind::frame:
        return "frame";
    case kind::call:
        return "call";
    case kind::module:
        return "module";
    case kind::copy:
        return "copy";
    case kind::mailbox:
        return "mailbox";
    case kind::bus:
        return "bus";
    }
    return "?";
}

const char* level_name(level l) {
    switch (l) {
    case level::stages:
        return "stages";
    case level::transfers:
        return "transfers";
    case level::all:
        return "all";
    }
    return "?";
}

std::optional<level> level_from_name(const std::string& name) {
    for (const level l : {level::stages, level::transfers, level::all})
        if (name == level_name(l)) return l;
    return std::nullopt;
}

bool includes(level l, kind k) {
    switch (k) {
    case kind::stage:
    case kind::frame:
        return true;
    case kind::call:
    case kind::module:
    case kind::copy:
    case kind::mailbox:
        return l != level::stages;
    case kind::bus:
        return l == level::all;
    }
    return false;
}

void recorder::open(std::ostream& out, level l) {
    if (out_) throw std::logic_error("trace: a trace is already open");
    out_ = &out;
    level_ = l;
    tid_.clear();
    batch_ = "{\"traceEvents\":[";
    batched_ = peak_batched_ = 0;
    written_ = 0;
    first_event_ = true;
}

// The separator before an event; a full batch goes to the stream first.
void recorder::begin_event() {
    if (batched_ == batch_events) write_batch();
    batch_ += first_event_ ? "\n" : ",\n";
    first_event_ = false;
    ++batched_;
    if (batched_ > peak_batched_) peak_batched_ = batched_;
}

void recorder::write_batch() {
    out_->write(batch_.data(), std::streamsize(batch_.size()));
    written_ += batched_;
    batch_.clear();
    batched_ = 0;
}

void recorder::add(kind k, const std::string& track, const std::string& name,
                   const sc_core::sc_time& start, const sc_core::sc_time& end, trace::args extra) {
    if (!enabled(k)) return;
    auto [at, added] = tid_.emplace(track, int(tid_.size()) + 1);
    const std::string tid = std::to_string(at->second);
    if (added) {
        begin_event();
        batch_ += "{\"name\":\"thread_name\",\"ph\":\"M\",\"pid\":1,\"tid\":" + tid +
                  ",\"args\":{\"name\":" + json_string(track) + "}}";
    }
    begin_event();
    batch_ += "{\"name\":" + json_string(name) + ",\"cat\":\"" + kind_name(k) +
              "\",\"ph\":\"X\",\"ts\":" + micros(start) +
              ",\"dur\":" + micros(end < start ? sc_core::SC_ZERO_TIME : end - start) +
              ",\"pid\":1,\"tid\":" + tid;
    if (!extra.empty()) {
        batch_ += ",\"args\":{";
        for (std::size_t i = 0; i < extra.size(); ++i)
            batch_ +=
                (i ? "," : "") + json_string(extra[i].first) + ':' + json_string(extra[i].second);
        batch_ += '}';
    }
    batch_ += '}';
}

void recorder::close() {
    if (!out_) throw std::logic_error("trace: no trace is open");
    int sort_index = 0;
    for (const auto& [track, tid] : tid_) { // in name order
        begin_event();
        batch_ += "{\"name\":\"thread_sort_index\",\"ph\":\"M\",\"pid\":1,\"tid\":" +
                  std::to_string(tid) +
                  ",\"args\":{\"sort_index\":" + std::to_string(++sort_index) + "}}";
    }
    batch_ += "\n]}\n";
    write_batch();
    out_ = nullptr;
}

void recorder::abandon() {
    out_ = nullptr;
    batch_.clear();
    batched_ = 0;
}

recorder& global() {
    static recorder r;
    return r;
}

file::file(const std::string& path, level l) : path_(path), out_(path, std::ios::binary) {
    if (!out_) throw std::runtime_error(path + ": cannot write");
    global().open(out_, l);
    open_ = true;
}

file::~file() {
    if (open_) global().abandon();
}

void file::finish() {
    open_ = false;
    global().close();
    out_.close();
    if (!out_) throw std::runtime_error(path_ + ": cannot write");
}

} // namespace lnt::models::trace
