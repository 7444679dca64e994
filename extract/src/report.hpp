// The map's own quality report (utrench-extract --report): what each input gave, how much
// of the streets has facades, and where the map disagrees with itself.
#pragma once

#include <string>
#include <vector>

#include "urbantrench/extract/extract.hpp"

namespace ut {
namespace extract {

// The report as JSON text. A side "disagrees with itself" when the robust spread of its
// stations' widths or heights (scaled MAD) exceeds profile_threshold_m: one median does not
// describe it (a gap, a tower among low houses), the case --split-on-profile cuts.
std::string quality_report_json(const ExtractOptions &opt, const Summary &sum, const LayerData &data,
                                const std::vector<ArcProfile> &profiles);

}  // namespace extract
}  // namespace ut
