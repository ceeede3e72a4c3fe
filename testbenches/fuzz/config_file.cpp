// Harness: a config file (`--config FILE`), read as `lnt-sim params` reads it: the registry
// loads the file, the algorithm's parameters are read and checked, and any key left over is an
// error. Documented failures: config::error, naming the file when the file itself is at fault.
#include "config/params.hpp"
#include "fuzz_support.hpp"
#include "lnt/params.hpp"

using namespace lnt;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = fuzz::write_input(data, size, "lnt.cfg");
    config::registry reg;
    if (!fuzz::expect_only<config::error>([&] { reg.load_file(path); }, path)) return 0;
    lnt_params p;
    if (!fuzz::expect_only<config::error>([&] { p = read_params(config::scope(reg, "lnt")); }))
        return 0;
    // What read_params accepted is consistent.
    fuzz::check(fuzz::expect_only<config::error>([&] { validate(p); }),
                "read_params returned parameters validate() rejects");
    fuzz::check(p.roi_row + p.roi_rows() <= p.dec_height() &&
                    p.roi_col + p.roi_cols() <= p.dec_width() && p.n > p.k,
                "read_params returned an inconsistent set");
    fuzz::expect_only<config::error>([&] { reg.check_all_used(); });
    fuzz::check(!reg.describe().empty(), "describe() lists nothing after read_params");
    return 0;
}
