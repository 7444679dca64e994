// The command-line frame the report tools share: a bad command line is a Fatal, and main()
// turns it, or any other exception, into a message and an exit status.
#pragma once

#include <exception>
#include <iostream>
#include <string>

#include "urbantrench_tools/safe_output.hpp"

namespace ut_report {

// A bad command line: its message, then the usage, exit status 2.
struct Fatal {
    std::string message;
};

// main() of a tool: installs the signal cleanup, returns run(argc, argv), after calling done() on that normal return (e.g.
// to free caches); a Fatal prints "tool: message" and the usage (2), any other exception
// "tool: error: what" (1).
template <typename Run, typename Done>
int guarded_main(const char *tool, const char *usage, int argc, char **argv, Run run, Done done) {
    // A SIGINT/SIGTERM removes the temporary files and folders of the outputs (exit 130/143).
    ut::io::install_signal_cleanup();
    try {
        const int rc = run(argc, argv);
        done();
        return rc;
    } catch (const Fatal &f) {
        std::cerr << tool << ": " << f.message << "\n" << usage;
        return 2;
    } catch (const std::exception &e) {
        std::cerr << tool << ": error: " << e.what() << "\n";
        return 1;
    }
}

}  // namespace ut_report
