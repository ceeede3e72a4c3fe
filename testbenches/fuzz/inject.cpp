// Harness: an `--inject FAULT` spec through testbench::parse_fault, as the command line parses
// it. Documented failures: config::error naming the spec (or its start). A parsed spec keeps its
// text, names a target where its kind has one, and has a bit within its kind's range.
#include "fuzz_support.hpp"
#include "testbench/faults.hpp"

using namespace lnt;
using kind = testbench::fault_spec::kind;

// faults.cpp uses the component library, and so SystemC, whose library wants an sc_main; the
// harness never elaborates anything.
int sc_main(int, char**) {
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string spec = fuzz::as_string(data, size);
    if (spec.find('\0') != std::string::npos) return 0; // a command-line argument cannot hold one
    testbench::fault_spec f;
    // Errors name the spec (its first 32 characters at least: a long one is cut).
    if (!fuzz::expect_only<config::error>([&] { f = testbench::parse_fault(spec); },
                                          "--inject " + spec.substr(0, 32)))
        return 0;
    fuzz::check(f.text == spec, "the parsed spec does not keep its text");
    const bool named = f.type == kind::flip || f.type == kind::mailbox || f.type == kind::fsl;
    fuzz::check(!named || !f.target.empty(), "a parsed spec without its target");
    fuzz::check(f.bit <= (f.type == kind::fsl ? 31u : 7u), "a bit outside the word or byte");
    return 0;
}
