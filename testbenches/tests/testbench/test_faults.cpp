// Fault injection: every fault kind planted in V1 and the outcome the run classifies (masked,
// sdc, detected), the first difference named by stage, memory and address, and corrupted
// mailbox words that end in a classified outcome, never a crash. Each simulating TEST runs in
// its own process; the mailbox sweep forks one child per fault.
#include "config/params.hpp"
#include "lnt/params.hpp"
#include "streams/streams.hpp"
#include "testbench/faults.hpp"
#include "testbench/testbench.hpp"
#include "variants/common/distribution_layout.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

using namespace lnt;
using testbench::fault_spec;
using testbench::parse_fault;
using testbench::variant_run;

namespace {

std::vector<streams::frame> frames(int n) {
    streams::stream_options o;
    o.max_frames = n;
    auto s = streams::open_stream("synthetic", o);
    std::vector<streams::frame> out;
    for (streams::frame f; s->next(f);) out.push_back(std::move(f));
    return out;
}

variant_run run_with(const std::vector<std::string>& specs, int n = 2) {
    config::registry reg;
    testbench::run_options o;
    for (const std::string& s : specs) o.faults.push_back(parse_fault(s));
    const std::vector<streams::frame> in = frames(n);
    std::size_t next = 0;
    return testbench::run_variant(
        "v1", reg, lnt_params{},
        [&](streams::frame& f) {
            if (next == in.size()) return false;
            f = in[next++];
            return true;
        },
        o);
}

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

} // namespace

// ---- specs ---------------------------------------------------------------------------------

TEST(FaultSpec, ParsesEveryKind) {
    const fault_spec f = parse_fault("flip:v1.pu1.lmb:0x8000:7@1200");
    EXPECT_EQ(f.type, fault_spec::kind::flip);
    EXPECT_EQ(f.target, "v1.pu1.lmb");
    EXPECT_EQ(f.byte, 0x8000u);
    EXPECT_EQ(f.bit, 7u);
    EXPECT_EQ(f.when, 1200u);
    EXPECT_EQ(parse_fault("cdma-drop@12").type, fault_spec::kind::cdma_drop);
    EXPECT_EQ(parse_fault("cdma-drop@12").when, 12u);
    const fault_spec c = parse_fault("cdma-flip:3@4");
    EXPECT_EQ(c.type, fault_spec::kind::cdma_flip);
    EXPECT_EQ(c.bit, 3u);
    EXPECT_EQ(c.when, 4u);
    const fault_spec m = parse_fault("mailbox:v1.mb_pu0_pu1@0");
    EXPECT_EQ(m.type, fault_spec::kind::mailbox);
    EXPECT_EQ(m.target, "v1.mb_pu0_pu1");
}

TEST(FaultSpec, MalformedSpecsAreErrorsNamingThem) {
    for (const char* bad : {"flip:v1.m:0:8@0", "flip:v1.m:x:0@0", "cdma-drop", "cdma-drop@-1",
                            "cdma-flip:9@0", "mailbox:@3", "bitrot@5", ""}) {
        try {
            parse_fault(bad);
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const config::error& e) {
            EXPECT_TRUE(contains(e.what(), std::string("--inject ") + bad)) << e.what();
        }
    }
}

TEST(FaultSpec, UnknownTargetsListWhatExists) {
    try {
        run_with({"flip:v1.nowhere:0:0@0"}, 1);
        ADD_FAILURE() << "no error for an unknown memory";
    } catch (const config::error& e) {
        EXPECT_TRUE(contains(e.what(), "no memory 'v1.nowhere'")) << e.what();
        EXPECT_TRUE(contains(e.what(), "v1.pu1.lmb")) << e.what();
        EXPECT_TRUE(contains(e.what(), "v1.ddr")) << e.what();
    }
}

// ---- outcomes --------------------------------------------------------------------------------

// The firmware's written schedule (variants/common/pu0_firmware.cpp) makes transfer 7 the first
// copy of four decimated rows from Da to DDR: transfers 0-1 fill Ba and Bb, each of input row
// pairs 0..4 refills one (2..6), and after pair 4 decimated rows 0-3 are complete. Its last
// 256-byte burst holds bytes 3584..3839 of those rows; dropped, the decimated frame in DDR keeps
// stale bytes there, which only the intermediate check sees first.
TEST(Faults, DroppedCdmaBurstOfDecimatedRowsIsNamedAtItsAddress) {
    const variant_run r = run_with({"cdma-drop@7"});
    ASSERT_EQ(r.faults.size(), 1u);
    EXPECT_TRUE(r.faults[0].fired);
    EXPECT_EQ(r.outcome, "sdc");
    ASSERT_FALSE(r.mismatches.empty());
    const std::string& first = r.mismatches.front();
    char address[32];
    std::snprintf(address, sizeof address, "0x%llx",
                  static_cast<unsigned long long>(variants::distribution::decimated_base + 3584));
    EXPECT_TRUE(contains(first, "frame 0")) << first;
    EXPECT_TRUE(
        contains(first, "S1: decimated frame element 3584 at v1.ddr " + std::string(address)))
        << first;
}

TEST(Faults, FlippedLastByteOfATransferIsSilentCorruption) {
    const variant_run r = run_with({"cdma-flip:7@7"}); // the same transfer, its byte 3839
    EXPECT_TRUE(r.faults.at(0).fired);
    EXPECT_EQ(r.outcome, "sdc");
    ASSERT_FALSE(r.mismatches.empty());
    EXPECT_TRUE(contains(r.mismatches.front(), "S1: decimated frame element 3839"))
        << r.mismatches.front();
}

// The camera has written frame 0 by cycle 1,228,882 (640 x 480 x 3 bytes at 25 Mpixel/s) and
// PU0 reads the last input row about 22 M cycles later: a flip in that row between the two
// changes the input the variant sees and golden does not.
TEST(Faults, FlippedInputPixelInDdrIsSilentCorruption) {
    const uint64_t last_row = 479ull * 640 * 3;
    const variant_run r =
        run_with({"flip:v1.ddr:" + std::to_string(last_row + 300) + ":6@1300000"});
    EXPECT_TRUE(r.faults.at(0).fired);
    EXPECT_EQ(r.faults.at(0).cycle, 1300000u);
    EXPECT_EQ(r.outcome, "sdc");
}

TEST(Faults, FlipInMemoryNothingReadsIsMasked) {
    const variant_run r = run_with({"flip:v1.ddr:" + std::to_string((512ull << 20) - 1) + ":0@0"});
    EXPECT_TRUE(r.faults.at(0).fired);
    EXPECT_EQ(r.outcome, "masked");
    EXPECT_TRUE(r.mismatches.empty());
}

TEST(Faults, FaultWhoseTriggerNeverComesIsReportedUnfired) {
    const variant_run r = run_with({"cdma-drop@100000000"}, 1);
    EXPECT_FALSE(r.faults.at(0).fired);
    EXPECT_EQ(r.outcome, "masked");
}

// PU0's first word to PU1 is msg_roi_ready | valid (0x01000001); incremented, it says the ROI
// is invalid (bit 0 clear), so PU1 never frees M and PU0 waits for it forever: the run hangs,
// and the outcome names who waits on what.
TEST(Faults, CorruptedRoiReadyWordHangsAndIsDetected) {
    const variant_run r = run_with({"mailbox:v1.mb_pu0_pu1@0"});
    EXPECT_TRUE(r.faults.at(0).fired);
    EXPECT_EQ(r.outcome, "detected");
    EXPECT_TRUE(contains(r.detection, "stopped after 1 of 2 frames")) << r.detection;
    EXPECT_TRUE(contains(r.detection, "pu0 waits for")) << r.detection;
    EXPECT_TRUE(contains(r.detection, "mb_pu0_pu1")) << r.detection;
}

// Every word PU0 sends a scoring PU in frame 0 names a buffer 0 or 1; the increment turns
// buffer 1 into 2, which the firmware rejects instead of indexing past its buffers.
TEST(Faults, CorruptedBufferNumberIsDetectedNotACrash) {
    // Word 1 to PU2 is the sub-image message for buffer 1 (words alternate sub-images 0, 1).
    const variant_run r = run_with({"mailbox:v1.mb_pu0_pu2@1"});
    EXPECT_TRUE(r.faults.at(0).fired);
    EXPECT_EQ(r.outcome, "detected");
    EXPECT_TRUE(contains(r.detection, "names buffer 2 of 2")) << r.detection;
}

// A sweep of corrupted words over every mailbox of V1: each run ends classified (masked, sdc
// or detected), none crashes, and the sweep meets more than one class. One forked child per
// fault (one SystemC kernel each), two at a time as the machine has two cores.
TEST(Faults, CorruptedMailboxWordsNeverCrashTheSimulator) {
    const char* boxes[] = {"v1.mb_pu0_pu1", "v1.mb_pu0_pu2", "v1.mb_pu0_pu3",
                           "v1.mb_pu1_pu2", "v1.mb_pu1_pu3", "v1.mb_pu2_pu3"};
    const unsigned words[] = {0, 1, 2, 3, 5, 8, 40, 200};
    std::vector<std::string> specs;
    for (const char* box : boxes)
        for (unsigned w : words)
            specs.push_back(std::string("mailbox:") + box + "@" + std::to_string(w));
    std::map<int, int> classes; // exit code -> runs
    auto reap = [&](const std::string& spec, pid_t pid) {
        int status = 0;
        waitpid(pid, &status, 0);
        ASSERT_TRUE(WIFEXITED(status)) << spec << " died by signal " << WTERMSIG(status);
        const int code = WEXITSTATUS(status);
        EXPECT_TRUE(code == 0 || code == 3 || code == 4) << spec << ": exit code " << code;
        ++classes[code];
    };
    for (std::size_t i = 0; i < specs.size(); i += 2) {
        std::vector<std::pair<std::string, pid_t>> pair;
        for (std::size_t j = i; j < std::min(i + 2, specs.size()); ++j) {
            std::fflush(nullptr);
            const pid_t pid = fork();
            ASSERT_GE(pid, 0);
            if (pid == 0) {
                int code = 12;
                try {
                    const std::string outcome = run_with({specs[j]}, 1).outcome;
                    code = outcome == "masked"     ? 0
                           : outcome == "sdc"      ? 3
                           : outcome == "detected" ? 4
                                                   : 11;
                } catch (...) {
                }
                _exit(code);
            }
            pair.emplace_back(specs[j], pid);
        }
        for (const auto& [spec, pid] : pair) reap(spec, pid);
    }
    EXPECT_GE(classes.size(), 2u) << "every corrupted word had the same outcome";
    EXPECT_GT(classes[4], 0) << "no corrupted word was detected";
    for (const auto& [code, n] : classes)
        std::cout << "outcome code " << code << ": " << n << " runs\n";
}
