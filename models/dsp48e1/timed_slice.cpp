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
}

attributes pipeline_registers::apply(attributes a) const {
    a.areg = a.breg = a.acascreg = a.bcascreg = areg;
    a.creg = creg;
    a.mreg = a.multiplier() ? mreg : 0; // without the multiplier MREG must be 0
    a.preg = preg;
    a.validate();
    return a;
}

} // namespace lnt::models::dsp48e1
