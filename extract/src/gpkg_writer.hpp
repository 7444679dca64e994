// The map file writer shared by utrench-extract and utrench-merge.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "urbantrench/extract/extract.hpp"

class OGRLayer;

namespace ut {
namespace extract {

// One row of ut_inputs.
struct InputRow {
    std::string path, role;
    long long size_bytes = 0;
    std::string sha256;
};

// One row of ut_openings (layout 1.2).
struct OpeningRow {
    std::int64_t arc_id = 0, cross_arc_id = 0;
    int side = 0;  // +1 left, -1 right
    double start_m = 0.0, end_m = 0.0;
    bool at_last_node = false;
};

// The rows of these inputs (a folder: one per file), each file hashed. Throws Error.
std::vector<InputRow> input_rows(const std::vector<InputFile> &inputs, const HashCache *cache = nullptr);

// Writes a map atomically (temp file beside the target, renamed when complete): the
// schema, ut_arcs filled by write_features inside one transaction, the metadata (the
// writer adds layout_version_major/minor, created_utc, software_version), the input rows,
// then the R-tree. Throws Error; on error no file is left and the target is untouched.
// openings: the rows of ut_openings, written in the same transaction.
void write_map_file(const std::string &path, const std::function<void(OGRLayer &)> &write_features,
                    const std::map<std::string, std::string> &metadata, const std::vector<InputRow> &rows,
                    const std::vector<OpeningRow> &openings = {});

}  // namespace extract
}  // namespace ut
