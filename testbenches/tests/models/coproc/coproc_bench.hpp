// Drives a co-processor over its two FSL links the way its PU does, in a SystemC simulation
// (one per test process): a writer thread puts the words, each at the cycle the script gives
// (or as soon as the link takes it), and a reader thread gets a given number of result words.
#pragma once
#include "models/common/initiator.hpp"
#include "models/coproc/coprocessor.hpp"

#include <cstdint>
#include <exception>
#include <systemc>
#include <vector>

namespace lnt::test {

struct coproc_registry {
    config::registry reg;
    // The writer and the reader are two threads, and a co-processor cannot stall on a full
    // data_out: the reader drains it only when the writer yields, so the rig keeps the quantum
    // short (50 cycles) against the FIFOs' depth. (A variant's PU puts and gets in one thread.)
    explicit coproc_registry(std::initializer_list<std::pair<const char*, const char*>> sets = {}) {
        reg.set("sim.quantum_ns", "500", "test");
        for (const auto& [k, v] : sets) reg.set(k, v, "test");
        models::apply_global_quantum(reg);
    }
    config::scope scope(const char* name = "cp") { return config::scope(reg, name); }
};

// The latency of slice `s` of a co-processor `CP` built with the settings `sets` (its pipeline
// registers, `cp.dsp.*`).
template <class CP>
unsigned slice_latency(std::initializer_list<std::pair<const char*, const char*>> sets,
                       std::size_t s) {
    coproc_registry reg(sets);
    CP cp("cp", reg.scope());
    return cp.latency(s);
}

// One word the writer puts: not before cycle `at` (0: as soon as the previous put ends).
struct scripted_word {
    models::fsl_word word;
    uint64_t at = 0;
};
inline scripted_word command(uint8_t opcode, uint32_t count, uint64_t at = 0) {
    return {{models::coproc::command_word(opcode, count), true}, at};
}
inline scripted_word data(uint32_t value, uint64_t at = 0) {
    return {{value, false}, at};
}

struct received_word {
    models::fsl_word word;
    uint64_t readable_cycle; // the cycle the reader's get started (it never waits before)
};

struct coproc_run {
    std::vector<uint64_t> put_cycles; // the cycle each put started (after any full-FIFO stall)
    std::vector<received_word> results;
};

// Puts `script` into `cp`, gets `results` words; runs the simulation to its end.
inline coproc_run drive(models::coproc::coprocessor& cp, const std::vector<scripted_word>& script,
                        std::size_t results) {
    coproc_run run;
    std::exception_ptr error; // a co-processor's error, thrown in the writer's put
    const sc_core::sc_time period = cp.clock_period();
    const auto cycle_of = [&](const sc_core::sc_time& t) { return t.value() / period.value(); };
    sc_core::sc_spawn(
        [&] {
            models::timeline t;
            try {
                for (const scripted_word& s : script) {
                    t.advance_to(period * double(s.at));
                    cp.from_pu().put(s.word, t);
                    // The put ended put_cycles after its start.
                    run.put_cycles.push_back(cycle_of(t.now()) - cp.from_pu().put_cycles());
                }
            } catch (...) {
                error = std::current_exception();
                sc_core::sc_stop();
            }
        },
        "writer");
    sc_core::sc_spawn(
        [&] {
            models::timeline t;
            for (std::size_t i = 0; i < results; ++i) {
                const models::fsl_word w = cp.to_pu().get(t);
                run.results.push_back({w, cycle_of(t.now()) - cp.to_pu().get_cycles()});
            }
        },
        "reader");
    sc_core::sc_start();
    if (error) std::rethrow_exception(error);
    return run;
}

} // namespace lnt::test
