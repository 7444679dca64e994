// The command line of every tool: one option loop, one way to read an option's value and a
// number, one kind of error for a bad command line, and one main() frame that turns it (or
// any other exception) into a message and an exit status. Header-only, C++17.
//
//     ut::cli::Args args(argc, argv);
//     while (args.next()) {
//         if (args.is("--map")) map = args.value();
//         else if (args.is("--step-s")) step_s = args.number_in(1e-3, 3600.0);
//         else args.unknown();
//     }
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "urbantrench_tools/safe_output.hpp"

namespace ut::cli {

// A bad command line: what is wrong, in the tool's words. main() prints it with the usage.
struct UsageError {
    std::string message;
};

// A finite number that is the whole of text (strtod, so "1e3" and "-0.5" are numbers and
// "", "3 m", "nan" and "inf" are not).
inline bool parse_number(const std::string &text, double *out) {
    if (text.empty()) return false;
    char *end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) return false;
    *out = v;
    return true;
}

// Comma-separated numbers, each as parse_number() reads it; at least one.
inline bool parse_numbers(const std::string &text, std::vector<double> *out) {
    std::vector<double> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        double x = 0.0;
        if (!parse_number(item, &x)) return false;
        v.push_back(x);
    }
    if (v.empty() || (!text.empty() && text.back() == ',')) return false;
    *out = std::move(v);
    return true;
}

// The arguments after the program's name, one option at a time.
class Args {
  public:
    Args(int argc, char **argv) : argc_(argc), argv_(argv) {}

    // Moves to the next option; false when none is left.
    bool next() {
        if (i_ + 1 >= argc_) return false;
        option_ = argv_[++i_];
        return true;
    }
    const std::string &option() const { return option_; }
    bool is(const char *name) const { return option_ == name; }

    // The option's value (the next argument), whatever it looks like.
    std::string value() {
        if (i_ + 1 >= argc_) throw UsageError{option_ + " needs a value"};
        return argv_[++i_];
    }
    // The same with the tool's own message for a missing value.
    std::string value(const std::string &missing) {
        if (i_ + 1 >= argc_) throw UsageError{missing};
        return argv_[++i_];
    }
    // The value as a finite number.
    double number() {
        const std::string v = value();
        double x = 0.0;
        if (!parse_number(v, &x)) throw UsageError{option_ + ": '" + v + "' is not a number"};
        return x;
    }
    // The same with the tool's own message for a missing value or one that is not a number.
    double number(const std::string &bad) {
        double x = 0.0;
        if (!parse_number(value(bad), &x)) throw UsageError{bad};
        return x;
    }
    // A finite number > 0.
    double positive() {
        const std::string v = value();
        double x = 0.0;
        if (!parse_number(v, &x) || !(x > 0.0))
            throw UsageError{option_ + ": '" + v + "' is not a positive number"};
        return x;
    }
    // A finite number in [lo, hi].
    double number_in(double lo, double hi) {
        const std::string v = value();
        double x = 0.0;
        if (!parse_number(v, &x) || x < lo || x > hi) {
            std::ostringstream m;
            m << option_ << ": '" << v << "' is not a number in [" << lo << ", " << hi << "]";
            throw UsageError{m.str()};
        }
        return x;
    }
    // A whole number in [lo, hi].
    long integer_in(long lo, long hi) {
        const std::string v = value();
        double x = 0.0;
        if (!parse_number(v, &x) || x != std::floor(x) || x < static_cast<double>(lo) ||
            x > static_cast<double>(hi)) {
            std::ostringstream m;
            m << option_ << ": '" << v << "' is not a whole number in [" << lo << ", " << hi << "]";
            throw UsageError{m.str()};
        }
        return static_cast<long>(x);
    }
    // Comma-separated numbers.
    std::vector<double> numbers() {
        const std::string v = value();
        std::vector<double> x;
        if (!parse_numbers(v, &x))
            throw UsageError{option_ + ": '" + v + "' is not a comma-separated list of numbers"};
        return x;
    }
    // A GPS time as WEEK,TOW (e.g. 1900,126641.7): week >= 0, 0 <= tow < 604800 s.
    void week_tow(int *week, double *tow_s) {
        const std::string v = value();
        const auto comma = v.find(',');
        double w = 0.0, t = 0.0;
        if (comma == std::string::npos || !parse_number(v.substr(0, comma), &w) ||
            !parse_number(v.substr(comma + 1), &t) || w < 0.0 || w != std::floor(w) || w > 1e6 || t < 0.0 ||
            t >= 604800.0)
            throw UsageError{option_ + " wants WEEK,TOW (e.g. 1900,126641.7), got '" + v + "'"};
        *week = static_cast<int>(w);
        *tow_s = t;
    }
    [[noreturn]] void unknown() const { throw UsageError{"unknown option " + option_}; }

  private:
    int argc_;
    char **argv_;
    int i_ = 0;
    std::string option_;
};

// main() of a tool: installs the output cleanup on SIGINT/SIGTERM, returns run(argc, argv),
// calling done() after a normal return (to free caches, say). A UsageError prints
// "tool: message" and the usage and returns usage_status; any other exception prints
// "tool: error: what" and returns 1.
template <typename Run, typename Done>
int guarded_main(const char *tool, const char *usage, int usage_status, int argc, char **argv, Run run,
                 Done done) {
    ut::io::install_signal_cleanup();
    try {
        const int rc = run(argc, argv);
        done();
        return rc;
    } catch (const UsageError &e) {
        std::cerr << tool << ": " << e.message << "\n" << usage;
        return usage_status;
    } catch (const std::exception &e) {
        std::cerr << tool << ": error: " << e.what() << "\n";
        return 1;
    }
}

template <typename Run>
int guarded_main(const char *tool, const char *usage, int usage_status, int argc, char **argv, Run run) {
    return guarded_main(tool, usage, usage_status, argc, argv, run, [] {});
}

}  // namespace ut::cli
