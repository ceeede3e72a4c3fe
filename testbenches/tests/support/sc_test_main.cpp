// Test main for SystemC tests: sc_main runs the GoogleTest cases, and any SystemC warning or
// error becomes a test failure instead of a line on the console.
#include <gtest/gtest.h>
#include <systemc>

namespace {
class systemc_report_listener : public ::testing::EmptyTestEventListener {
    void OnTestStart(const ::testing::TestInfo&) override {
        using namespace sc_core;
        sc_report_handler::set_actions(SC_WARNING, SC_DISPLAY | SC_THROW);
        sc_report_handler::set_actions(SC_ERROR, SC_DISPLAY | SC_THROW);
    }
};
} // namespace

int sc_main(int argc, char* argv[]) {
    ::testing::InitGoogleTest(&argc, argv);
    ::testing::UnitTest::GetInstance()->listeners().Append(new systemc_report_listener);
    return RUN_ALL_TESTS();
}
