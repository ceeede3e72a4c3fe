// The loop table (models/microblaze/loop_costs.hpp): every kernel loop and the HAL's and
// firmware's own loops, each with its sequence, its source and a mix that is the sequence's.
#include "models/microblaze/loop_costs.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

using lnt::loop;
using lnt::models::cost_of;
using lnt::models::firmware_loop;
using lnt::models::op;

namespace {

// ---- The table itself ---------------------------------------------------------------------

TEST(table, has_every_loop_with_its_sequence_and_an_estimate_source) {
    std::set<std::string> names;
    std::set<int> stages;
    for (std::size_t i = 0; i < lnt::loop_count; ++i) {
        const auto& c = cost_of(loop(i));
        EXPECT_EQ(std::string(c.name), lnt::loop_infos[i].name);
        EXPECT_EQ(c.stage, lnt::loop_infos[i].stage) << c.name;
        stages.insert(c.stage);
        names.insert(c.name);
    }
    for (std::size_t i = 0; i < lnt::models::firmware_loop_count; ++i) {
        const auto& c = cost_of(firmware_loop(i));
        EXPECT_EQ(c.stage, 0) << c.name;
        names.insert(c.name);
    }
    EXPECT_EQ(names.size(), lnt::loop_count + lnt::models::firmware_loop_count) << "unique names";
    EXPECT_EQ(stages, (std::set<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
    for (const auto& c : lnt::models::loop_costs()) {
        EXPECT_EQ(std::string(c.source).rfind("estimate", 0), 0u) << c.name;
        ASSERT_FALSE(c.sequence.empty()) << c.name;
        uint32_t listed = 0;
        for (const auto& i : c.sequence) {
            EXPECT_GT(i.count, 0u) << c.name;
            EXPECT_GT(std::string(i.text).size(), 3u) << c.name;
            if (!i.via_view) listed += i.count;
            if (i.via_view) {
                EXPECT_TRUE(i.cls == op::load || i.cls == op::store) << c.name;
            }
        }
        EXPECT_EQ(c.mix.instructions(), listed) << c.name << ": the mix is the listed sequence";
        // Every loop but the straight-line shift_stats branches somewhere in a trip.
        if (std::string(c.name) != "shift_stats") {
            EXPECT_GE(c.mix[op::branch_taken] + c.mix[op::branch_taken_unfilled] +
                          c.mix[op::branch_not_taken],
                      1u)
                << c.name;
        }
    }
}

// The double counts issue 7 found: vsum and the row sums are views, their loads are the views'.
TEST(table, view_loads_are_not_in_the_mixes) {
    EXPECT_EQ(cost_of(loop::decimate_horizontal).mix[op::load], 0u);
    EXPECT_EQ(cost_of(loop::decimate_vertical).mix[op::load], 0u);
    EXPECT_EQ(cost_of(loop::horizon_row).mix[op::load], 0u);
    uint32_t vertical_view_loads = 0;
    for (const auto& i : cost_of(loop::decimate_vertical).sequence)
        if (i.via_view && i.cls == op::load) vertical_view_loads += i.count;
    EXPECT_EQ(vertical_view_loads, 5u) << "one load per source row, the centre row's once";
}

} // namespace
