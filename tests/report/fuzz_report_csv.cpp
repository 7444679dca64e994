// libFuzzer target for the report tools' CSV readers: CsvTable::parse and every numeric
// access, then load_epochs() with its row validation on the same bytes (through a file,
// as the tools read it). Exceptions are the documented way to refuse bad input.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "replay_data.hpp"
#include "table_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    try {
        const ut_report::CsvTable t = ut_report::CsvTable::parse(text, "fuzz");
        for (std::size_t r = 0; r < t.row_count(); ++r) {
            for (const char *col : {"gps_week", "tow_s", "hpl_m", "err_h_m"}) {
                if (!t.has_column(col)) continue;
                try {
                    (void)t.number(r, t.column(col));
                } catch (const std::runtime_error &) {
                }
            }
        }
    } catch (const std::runtime_error &) {
    }
    static const std::string path = "/tmp/ut_fuzz_report_csv." + std::to_string(static_cast<long>(getpid()));
    if (FILE *f = std::fopen(path.c_str(), "wb")) {
        std::fwrite(data, 1, size, f);
        std::fclose(f);
        try {
            ut_report::EpochRejects rejects;
            const auto epochs = ut_report::load_epochs(path, &rejects);
            (void)rejects.summary();
            for (const auto &e : epochs)
                if (!ut_report::valid_mode_name(e.mode)) __builtin_trap();
        } catch (const std::runtime_error &) {
        }
        std::remove(path.c_str());
    }
    return 0;
}
