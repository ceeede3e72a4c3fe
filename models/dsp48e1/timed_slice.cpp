#include "models/dsp48e1/timed_slice.hpp"

namespace lnt::models::dsp48e1 {

pipeline_registers::pipeline_registers(const config::scope& dsp) {
    const auto reg = [&](const char* key, const char* what) {
        return static_cast<unsigned>(dsp.get_int(
            key, 1, 0, 1,
            std::string(what) + " pipeline register of the slices (UG369; timing-facts.md "
                                "DSP48E1 \"latency from registers\")"));
    };
    areg = reg("areg", "AREG/BREG: A and B input");
    creg = reg("creg", "CREG: C input");
    mreg = reg("mreg", "MREG: multiplier output (slices that multiply)");
    preg = reg("preg", "PREG: P output (1 is needed wherever P feeds back)");
    ctrlreg =
        reg("ctrlreg", "OPMODEREG, ALUMODEREG, INMODEREG, CARRYINSELREG, CARRYINREG: control input "
                       "(the controls come with the operands, so with 1 the latency stays that of "
                       "OPMODE's path: AREG = 0 shortens it only with ctrlreg = 0)");
    preg_key_ = dsp.key("preg");
}

void pipeline_registers::require_preg(const std::string& slices) const {
    if (preg == 0)
        throw config::error(preg_key_ + " = 0: " + slices +
                            " accumulate in P (OPMODE Z = P), which needs PREG = 1");
}

attributes pipeline_registers::apply(attributes a) const {
    a.areg = a.breg = a.acascreg = a.bcascreg = areg;
    a.creg = creg;
    a.mreg = a.multiplier() ? mreg : 0; // without the multiplier MREG must be 0
    a.preg = preg;
    a.opmodereg = a.alumodereg = a.inmodereg = a.carryinselreg = a.carryinreg = ctrlreg;
    a.validate();
    return a;
}

} // namespace lnt::models::dsp48e1
