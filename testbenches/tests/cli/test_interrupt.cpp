// A signal stops a SystemC simulation in the middle of a frame (src/cli/interrupt.hpp): the
// handler records it, the interrupter's thread asks the kernel to stop, and sc_start returns
// before the frame in flight completes. Each case is its own process (SystemC elaborates once).
#include "cli/interrupt.hpp"
#include "config/params.hpp"
#include "lnt/params.hpp"
#include "streams/streams.hpp"
#include "testbench/testbench.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <string>

using namespace lnt;

TEST(Interrupt, ASignalStopsTheSimulationInsideAFrame) {
    cli::install_interrupt_handlers();
    ASSERT_EQ(cli::interrupt_signal(), 0);
    config::registry reg;
    const lnt_params p = read_params(config::scope(reg, "lnt"));
    streams::stream_options so;
    so.max_frames = 3;
    const auto stream = streams::open_stream("synthetic", so);
    int supplied = 0, completed = 0;
    // The camera asks for frame 1 once it has captured frame 0, long (in simulated time and in
    // wall time) before the units finish frame 0: the signal comes while frame 0 is processed,
    // and the frame provider does not look at it. Only the interrupter can stop the run there.
    const testbench::frame_provider next = [&](streams::frame& f) {
        if (supplied == 1) std::raise(SIGTERM);
        if (!stream->next(f)) return false;
        ++supplied;
        return true;
    };
    testbench::run_options ro;
    ro.keep_frames = false;
    ro.on_frame = [&](const testbench::variant_frame&, const frame_result&) { ++completed; };
    std::string error;
    {
        const cli::simulation_interrupter stop_on_signal;
        try {
            testbench::run_variant("v1", reg, p, next, ro);
        } catch (const std::exception& e) {
            error = e.what();
        }
    }
    EXPECT_EQ(cli::interrupt_signal(), SIGTERM);
    EXPECT_EQ(completed, 0) << "the simulation ran on to the end of frame 0";
    EXPECT_LE(supplied, 2);
    // run_variant reads an early stop as the units running out of work; lnt-sim checks the
    // signal before it reads anything into that.
    EXPECT_NE(error.find("stopped after 0 of"), std::string::npos) << error;
    EXPECT_THROW(cli::throw_if_interrupted(), cli::interrupted);
}

TEST(Interrupt, TheFirstSignalIsTheOneReported) {
    cli::install_interrupt_handlers();
    std::raise(SIGINT);
    std::raise(SIGTERM);
    EXPECT_EQ(cli::interrupt_signal(), SIGINT);
    try {
        cli::throw_if_interrupted();
        ADD_FAILURE() << "no exception";
    } catch (const cli::interrupted& e) {
        EXPECT_EQ(e.signal, SIGINT);
        EXPECT_STREQ(e.what(), "interrupted (SIGINT)");
    }
}
