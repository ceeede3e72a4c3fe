// Precompiled into the SystemC targets (cmake/precompiled_headers.cmake). Dynamic processes on,
// as the units that spawn threads ask for before including <systemc>: a precompiled header comes
// first, so it has to ask for them itself.
#pragma once
#define SC_INCLUDE_DYNAMIC_PROCESSES
#include <systemc>
#include <tlm>
