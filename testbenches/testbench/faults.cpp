#include "testbench/faults.hpp"

#include "models/cdma/cdma.hpp"
#include "models/fsl/fsl_link.hpp"
#include "models/mailbox/mailbox.hpp"
#include "models/memory/memory.hpp"

#include <cctype>
#include <cstdlib>
#include <regex>

namespace lnt::testbench {
namespace {

const char* syntax =
    "flip:MEMORY:BYTE:BIT@CYCLE, cdma-drop@N, cdma-flip:BIT@N, mailbox:NAME@N or fsl:LINK[:BIT]@N";
// std::regex matches recursively, a stack frame or more a character: a spec of some 10^5
// characters (a command-line argument may have 131,071) overflowed the stack. Names and numbers
// of real specs are far shorter.
constexpr std::size_t max_spec_length = 256;

uint64_t number(const std::string& s, const std::string& spec, uint64_t max) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 0);
    if (s.empty() || !std::isdigit(static_cast<unsigned char>(s[0])) || *end || v > max)
        throw config::error("--inject " + spec + ": '" + s + "' is not a number in [0, " +
                            std::to_string(max) + "]");
    return v;
}

template <class T>
T* find_component(const std::string& name) {
    for (models::component* c : models::component::all())
        if (name == c->name())
            if (auto* t = dynamic_cast<T*>(c)) return t;
    return nullptr;
}

template <class T>
std::string names_of() {
    std::string s;
    for (models::component* c : models::component::all())
        if (dynamic_cast<T*>(c)) s += (s.empty() ? "" : ", ") + std::string(c->name());
    return s;
}

} // namespace

fault_spec parse_fault(const std::string& text) {
    static const std::regex flip(R"(flip:([^:@]+):([^:@]+):([^:@]+)@(.+))");
    static const std::regex cdma_drop(R"(cdma-drop@(.+))");
    static const std::regex cdma_flip(R"(cdma-flip:([^:@]+)@(.+))");
    static const std::regex mailbox(R"(mailbox:([^:@]+)@(.+))");
    static const std::regex fsl(R"(fsl:([^:@]+)(?::([^:@]+))?@(.+))");
    const uint64_t any = ~uint64_t{0};
    if (text.size() > max_spec_length)
        throw config::error("--inject " + text.substr(0, 32) + "...: longer than " +
                            std::to_string(max_spec_length) + " characters; expected " + syntax);
    std::smatch m;
    fault_spec f;
    f.text = text;
    if (std::regex_match(text, m, flip)) {
        f.type = fault_spec::kind::flip;
        f.target = m[1];
        f.byte = number(m[2], text, any);
        f.bit = unsigned(number(m[3], text, 7));
        f.when = number(m[4], text, any);
    } else if (std::regex_match(text, m, cdma_drop)) {
        f.type = fault_spec::kind::cdma_drop;
        f.when = number(m[1], text, any);
    } else if (std::regex_match(text, m, cdma_flip)) {
        f.type = fault_spec::kind::cdma_flip;
        f.bit = unsigned(number(m[1], text, 7));
        f.when = number(m[2], text, any);
    } else if (std::regex_match(text, m, mailbox)) {
        f.type = fault_spec::kind::mailbox;
        f.target = m[1];
        f.when = number(m[2], text, any);
    } else if (std::regex_match(text, m, fsl)) {
        f.type = fault_spec::kind::fsl;
        f.target = m[1];
        f.bit = m[2].matched ? unsigned(number(m[2], text, 31)) : 0;
        f.when = number(m[3], text, any);
    } else {
        throw config::error("--inject " + text + ": expected " + syntax);
    }
    return f;
}

std::vector<fault_target> fault_targets() {
    std::vector<fault_target> out;
    for (models::component* c : models::component::all())
        if (auto* mem = dynamic_cast<models::memory*>(c))
            out.push_back({c->name(), mem->size()});
        else if (dynamic_cast<models::mailbox*>(c) || dynamic_cast<models::fsl_link*>(c))
            out.push_back({c->name(), 0});
    return out;
}

void plant_faults(variants::variant& v, const std::vector<fault_spec>& faults,
                  std::vector<fault_record>& records) {
    variants::distribution_system& dist = v.distribution();
    const models::component& clock = dist.pu0;
    records.assign(faults.size(), {});
    for (std::size_t i = 0; i < faults.size(); ++i) {
        const fault_spec& f = faults[i];
        records[i].spec = f.text;
        fault_record* rec = &records[i];
        auto report = [rec, &clock](const std::string& what, const sc_core::sc_time& at) {
            rec->fired = true;
            rec->what = what;
            rec->cycle = clock.cycles_in(at);
        };
        switch (f.type) {
        case fault_spec::kind::flip: {
            models::memory* mem = find_component<models::memory>(f.target);
            if (!mem)
                throw config::error("--inject " + f.text + ": no memory '" + f.target +
                                    "' (memories: " + names_of<models::memory>() + ")");
            if (f.byte >= mem->size())
                throw config::error("--inject " + f.text + ": byte " + std::to_string(f.byte) +
                                    " is outside " + f.target + " (" + std::to_string(mem->size()) +
                                    " bytes)");
            const sc_core::sc_time at = clock.cycles(f.when);
            const uint64_t byte = f.byte;
            const unsigned bit = f.bit;
            sc_core::sc_spawn([mem, at, byte, bit, report] {
                sc_core::wait(at);
                uint8_t b = 0;
                mem->peek(byte, &b, 1);
                b ^= uint8_t(1u << bit);
                mem->poke(byte, &b, 1);
                report(std::string(mem->name()) + " byte " + std::to_string(byte) + " bit " +
                           std::to_string(bit) + " flipped",
                       at);
            });
            break;
        }
        case fault_spec::kind::cdma_drop:
        case fault_spec::kind::cdma_flip:
            dist.dma.plant_fault(f.when,
                                 f.type == fault_spec::kind::cdma_drop
                                     ? models::cdma::fault::drop_last_burst
                                     : models::cdma::fault::flip_last_byte,
                                 f.bit, report);
            break;
        case fault_spec::kind::mailbox: {
            models::mailbox* box = find_component<models::mailbox>(f.target);
            if (!box)
                throw config::error("--inject " + f.text + ": no mailbox '" + f.target +
                                    "' (mailboxes: " + names_of<models::mailbox>() + ")");
            box->plant_increment(f.when, report);
            break;
        }
        case fault_spec::kind::fsl: {
            models::fsl_link* link = find_component<models::fsl_link>(f.target);
            if (!link) {
                const std::string links = names_of<models::fsl_link>();
                throw config::error("--inject " + f.text + ": no FSL link '" + f.target + "' (" +
                                    (links.empty() ? "this variant has none" : "links: " + links) +
                                    ")");
            }
            link->plant_flip(f.when, f.bit,
                             [link, report](const std::string& what, const sc_core::sc_time& at) {
                                 report(std::string(link->name()) + " " + what, at);
                             });
            break;
        }
        }
    }
}

} // namespace lnt::testbench
