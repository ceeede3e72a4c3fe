// Prints the model's instruction mix per kernel loop (models/microblaze/loop_costs.cpp) for the
// calibration's comparison: every instruction of the loop's sequence by class, the accesses
// through a kernel's views included (the compiled code executes them; the model charges them
// to the view, not to the mix).
//
// Output: CSV, `loop,stage,<class>...` with the classes of instructions.hpp.
#include "models/microblaze/loop_costs.hpp"

#include <cstdio>

int main() {
    using namespace lnt::models;
    std::printf("loop,stage");
    for (std::size_t c = 0; c < op_count; ++c) std::printf(",%s", op_name(static_cast<op>(c)));
    std::printf("\n");
    for (std::size_t i = 0; i < lnt::loop_count; ++i) {
        const loop_cost& cost = loop_costs()[i];
        uint32_t by_class[op_count] = {};
        for (const insn& in : cost.sequence) by_class[static_cast<std::size_t>(in.cls)] += in.count;
        std::printf("%s,%d", cost.name, cost.stage);
        for (uint32_t n : by_class) std::printf(",%u", n);
        std::printf("\n");
    }
    return 0;
}
