// utrench-replay: see replay.hpp and tools/README.md.
#include <exception>
#include <iostream>

#include "replay.hpp"
#include "urbantrench_tools/safe_output.hpp"

int main(int argc, char **argv) {
    ut::io::install_signal_cleanup();
    try {
        bool exit_now = false;
        const auto options = ut::replay::parse_command_line(argc, argv, std::cout, std::cerr, &exit_now);
        if (!options) return exit_now ? 0 : 64;
        return ut::replay::run(*options, std::cout, std::cerr);
    } catch (const std::exception &ex) {
        // Only resource exhaustion or a bug gets here: readers report bad content as warnings.
        std::cerr << "utrench-replay: fatal: " << ex.what() << "\n";
        return 1;
    }
}
