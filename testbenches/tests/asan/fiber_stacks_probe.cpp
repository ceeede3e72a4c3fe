// The two situations in which SystemC's own stack-switch annotations leave AddressSanitizer on
// the wrong stack (cmake/asan/systemc_fiber_stacks.cpp), each followed by a C++ throw and catch:
//   probe main:   a thread terminates, then sc_main throws after the simulation;
//   probe thread: two threads wake on one event; the first ends, and the kernel enters the
//                 second straight from the dead one; the second throws.
//   probe first_entry: the first thread to run ends at once, and the kernel enters the second,
//                 which has not run yet, straight from the dead one; the second throws.
//   probe stacks N: N threads alive at once, each on a stack of its own (N beyond what
//                 systemc_fiber_stacks.cpp can record stops the program, saying so).
// Prints what it caught, and where ASan then believes the code's stack is if that is not the
// stack in use (whether ASan warns of that depends on where the stacks were mapped: the belief
// is checked, not only the reports); any AddressSanitizer report is the test's failure.
#include <sanitizer/asan_interface.h>
#include <systemc>

#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>

namespace {

// Long enough that std::string allocates and the throw unwinds real frames.
void throw_and_catch(const char* where) {
    try {
        throw std::runtime_error(std::string(where) + std::string(100, '.'));
    } catch (const std::exception& e) {
        std::cout << "caught on " << std::string(e.what()).substr(0, std::strlen(where)) << "\n";
    }
    char local = 0;
    const char* kind = __asan_locate_address(&local, nullptr, 0, nullptr, nullptr);
    if (!kind || std::strcmp(kind, "stack") != 0)
        std::cout << "ASan takes a local of the stack in use for " << (kind ? kind : "nothing")
                  << "\n";
}

struct two_threads : sc_core::sc_module {
    SC_HAS_PROCESS(two_threads);
    explicit two_threads(sc_core::sc_module_name name) : sc_module(name) {
        SC_THREAD(one);
        SC_THREAD(other);
        tick.notify(10, sc_core::SC_NS);
    }
    void one() { wake_then_end_or_throw(); }
    void other() { wake_then_end_or_throw(); }
    void wake_then_end_or_throw() {
        wait(tick);
        if (!one_ended) {
            one_ended = true;
            return;
        }
        throw_and_catch("thread");
    }
    sc_core::sc_event tick;
    bool one_ended = false;
};

struct first_entry_threads : sc_core::sc_module {
    SC_HAS_PROCESS(first_entry_threads);
    explicit first_entry_threads(sc_core::sc_module_name name) : sc_module(name) {
        SC_THREAD(one);
        SC_THREAD(other);
    }
    void one() { end_or_throw(); }
    void other() { end_or_throw(); }
    void end_or_throw() {
        if (!one_ended) {
            one_ended = true;
            return;
        }
        throw_and_catch("first_entry");
    }
    bool one_ended = false;
};

struct one_thread : sc_core::sc_module {
    SC_HAS_PROCESS(one_thread);
    explicit one_thread(sc_core::sc_module_name name) : sc_module(name) { SC_THREAD(run); }
    void run() { wait(10, sc_core::SC_NS); }
};

struct many_threads : sc_core::sc_module {
    many_threads(sc_core::sc_module_name name, int count) : sc_module(name) {
        sc_core::sc_spawn_options options;
        options.set_stack_size(64 * 1024);
        for (int i = 0; i < count; ++i)
            sc_core::sc_spawn([] { sc_core::wait(1, sc_core::SC_NS); },
                              sc_core::sc_gen_unique_name("waiter"), &options);
    }
};

} // namespace

int sc_main(int argc, char* argv[]) {
    const std::string mode = argc == 2 ? argv[1] : "";
    if (mode == "main") {
        one_thread probe("probe");
        sc_core::sc_start();
        throw_and_catch("main");
    } else if (mode == "thread") {
        two_threads probe("probe");
        sc_core::sc_start();
    } else if (mode == "first_entry") {
        first_entry_threads probe("probe");
        sc_core::sc_start();
    } else if (mode.rfind("stacks=", 0) == 0) {
        many_threads probe("probe", std::stoi(mode.substr(7)));
        sc_core::sc_start();
        std::cout << "ran\n";
    } else {
        std::cerr << "usage: fiber_stacks_probe main|thread|first_entry|stacks=N\n";
        return 2;
    }
    return 0;
}
