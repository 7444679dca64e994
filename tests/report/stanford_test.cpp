// Stanford diagram: region rules on hand-placed points, the files it writes, and its
// region counts against a recount done here from the same pairs.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <cairo.h>
#include <sys/stat.h>
#include <gtest/gtest.h>

#include "stanford.hpp"
#include "table_io.hpp"
#include "test_files.hpp"

namespace {

using ut_report::classify_region;
using ut_report::ErrorPlPair;
using ut_report::Region;

constexpr double kAlM = 40.0;

// Each point with the region the definitions give, worked out by hand (AL = 40 m).
struct Case {
    double error_m, pl_m;
    Region expected;
    const char *why;
};
const Case kCases[] = {
    {5.0, 10.0, Region::kNominal, "5 < 10 < 40"},
    {0.0, 0.5, Region::kNominal, "zero error, small PL"},
    {12.0, 10.0, Region::kMisleading, "10 <= 12 < 40"},
    {10.0, 10.0, Region::kMisleading, "PE == PL below AL: the bound is not kept, MI"},
    {39.99, 39.0, Region::kMisleading, "just under AL"},
    {40.0, 10.0, Region::kHazardous, "PE == AL with PL < AL: HMI"},
    {55.0, 39.99, Region::kHazardous, "PL just under AL"},
    {40.0, 39.0, Region::kHazardous, "PE == AL, PE > PL"},
    {10.0, 40.0, Region::kUnavailable, "PL == AL: unavailable"},
    {40.0, 40.0, Region::kUnavailable, "PE == PL == AL: unavailable, PE <= PL"},
    {45.0, 45.0, Region::kUnavailable, "PE == PL above AL: PE <= PL, unavailable"},
    {50.0, 45.0, Region::kUnavailableMisleading, "PL >= AL and PE > PL"},
    {40.5, 40.0, Region::kUnavailableMisleading, "PL == AL and PE > PL"},
    // Beyond the 60 m axes: still in their true regions.
    {75.0, 20.0, Region::kHazardous, "far right, below AL"},
    {5.0, 90.0, Region::kUnavailable, "far above"},
    {100.0, 80.0, Region::kUnavailableMisleading, "beyond both axes, PE > PL"},
    {80.0, 100.0, Region::kUnavailable, "beyond both axes, PE < PL"},
    {70.0, 10.0, Region::kHazardous, "beyond x only"},
};

TEST(StanfordRegions, HandPlacedPointsIncludingBoundaries) {
    for (const Case &c : kCases) {
        EXPECT_EQ(static_cast<int>(classify_region(c.error_m, c.pl_m, kAlM)), static_cast<int>(c.expected))
            << c.why << " (PE " << c.error_m << ", PL " << c.pl_m << ")";
    }
}

TEST(StanfordRegions, CountsOfTheHandPlacedSet) {
    std::vector<ErrorPlPair> pairs;
    for (const Case &c : kCases) pairs.push_back({c.error_m, c.pl_m});
    const ut_report::RegionCounts n = ut_report::count_regions(pairs, kAlM);
    // Counted by hand from the table above.
    EXPECT_EQ(n.of(Region::kNominal), 2);
    EXPECT_EQ(n.of(Region::kMisleading), 3);
    EXPECT_EQ(n.of(Region::kHazardous), 5);
    EXPECT_EQ(n.of(Region::kUnavailable), 5);
    EXPECT_EQ(n.of(Region::kUnavailableMisleading), 3);
    EXPECT_EQ(n.total(), 18);
    EXPECT_EQ(n.misleading_total(), 11);
}

// Reads back a regions CSV as key -> count.
std::vector<std::pair<std::string, long long>> read_regions_csv(const std::string &path) {
    std::istringstream in(ut_report_test::read_text(path));
    std::string line;
    std::vector<std::pair<std::string, long long>> rows;
    std::getline(in, line);
    EXPECT_EQ(line, "region,count,share");
    while (std::getline(in, line)) {
        const std::size_t a = line.find(','), b = line.find(',', a + 1);
        rows.push_back({line.substr(0, a), std::stoll(line.substr(a + 1, b - a - 1))});
    }
    return rows;
}

TEST(StanfordFiles, PointsBeyondTheAxesAreCountedInTheirTrueRegion) {
    const std::string dir = ut_report_test::make_temp_dir("beyond");
    // Five points beyond the 60 m axes. Clamping before classifying would move (100, 80)
    // onto the corner (60, 60), where PE == PL >= AL reads as unavailable, not unavailable MI.
    const std::vector<ErrorPlPair> pairs = {
        {100.0, 80.0}, {80.0, 100.0}, {75.0, 20.0}, {5.0, 90.0}, {61.0, 61.5}};
    ut_report::StanfordOptions opt;
    opt.alert_limit_m = kAlM;
    const ut_report::StanfordResult r = ut_report::write_stanford(pairs, opt, dir + "/beyond");
    EXPECT_EQ(r.beyond_axes, 5);
    EXPECT_DOUBLE_EQ(r.axis_max_m, 60.0);
    const auto rows = read_regions_csv(dir + "/beyond_regions.csv");
    ASSERT_EQ(rows.size(), 6u);
    const std::vector<std::pair<std::string, long long>> expected = {
        {"nominal", 0}, {"mi", 0}, {"hmi", 1}, {"unavailable", 3}, {"unavailable_mi", 1}, {"total", 5}};
    EXPECT_EQ(rows, expected);
}

// Pixel statistics from the PNG through Cairo's reader (independent of how it was drawn).
struct PixelStats {
    long long pixels = 0, non_white = 0, saturated = 0, distinct_hues = 0;
};

PixelStats png_pixel_stats(const std::string &path) {
    PixelStats s;
    cairo_surface_t *img = cairo_image_surface_create_from_png(path.c_str());
    if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(img);
        return s;
    }
    const int w = cairo_image_surface_get_width(img), h = cairo_image_surface_get_height(img);
    const int stride = cairo_image_surface_get_stride(img);
    const unsigned char *data = cairo_image_surface_get_data(img);
    bool hue_seen[12] = {};
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            std::uint32_t px;
            std::memcpy(&px, data + y * stride + x * 4, 4);
            const int r = static_cast<int>((px >> 16) & 0xFF), g = static_cast<int>((px >> 8) & 0xFF),
                      b = static_cast<int>(px & 0xFF);
            ++s.pixels;
            if (r < 250 || g < 250 || b < 250) ++s.non_white;
            const int mx = std::max({r, g, b}), mn = std::min({r, g, b});
            if (mx - mn > 150) {
                ++s.saturated;
                double hue = 0;
                if (mx == r)
                    hue = std::fmod((g - b) / static_cast<double>(mx - mn) + 6.0, 6.0);
                else if (mx == g)
                    hue = (b - r) / static_cast<double>(mx - mn) + 2.0;
                else
                    hue = (r - g) / static_cast<double>(mx - mn) + 4.0;
                hue_seen[static_cast<int>(hue * 2.0) % 12] = true;
            }
        }
    }
    for (const bool seen : hue_seen) s.distinct_hues += seen ? 1 : 0;
    cairo_surface_destroy(img);
    return s;
}

std::vector<ErrorPlPair> random_pairs(unsigned seed, int n) {
    std::mt19937 rng(seed);
    std::exponential_distribution<double> err(1.0 / 6.0);
    std::uniform_real_distribution<double> factor(0.5, 4.0), offset(0.0, 15.0);
    std::vector<ErrorPlPair> pairs;
    for (int i = 0; i < n; ++i) {
        const double e = err(rng);
        pairs.push_back({e, e * factor(rng) + offset(rng)});
    }
    return pairs;
}

TEST(StanfordFiles, PngHasTheRequestedSizeAndShowsColouredBins) {
    const std::string dir = ut_report_test::make_temp_dir("png");
    ut_report::StanfordOptions opt;
    opt.width_px = 700;
    opt.height_px = 640;
    opt.title = "test";
    opt.credit = "Map data (c) OpenStreetMap contributors, ODbL";
    ut_report::write_stanford(random_pairs(7, 5000), opt, dir + "/st");
    const ut_report_test::PngHeader h = ut_report_test::read_png_header(dir + "/st.png");
    ASSERT_TRUE(h.valid) << "not a PNG";
    EXPECT_EQ(h.width, 700u);
    EXPECT_EQ(h.height, 640u);
    const PixelStats s = png_pixel_stats(dir + "/st.png");
    ASSERT_EQ(s.pixels, 700LL * 640LL);
    // Non-blank: text, frame and bins cover part of the image, and the log colour map
    // spreads 5000 epochs over several hues (a single-colour plot would mean no scale).
    EXPECT_GT(s.non_white, s.pixels / 50);
    EXPECT_LT(s.non_white, s.pixels * 9 / 10);
    EXPECT_GT(s.saturated, 2000);
    EXPECT_GE(s.distinct_hues, 4);
}

TEST(StanfordFiles, SvgIsWellFormedXmlWithAnSvgRoot) {
    const std::string dir = ut_report_test::make_temp_dir("svg");
    ut_report::StanfordOptions opt;
    opt.credit = "credit line";
    ut_report::write_stanford(random_pairs(8, 300), opt, dir + "/st");
    const std::string svg = ut_report_test::read_text(dir + "/st.svg");
    ASSERT_FALSE(svg.empty());
    EXPECT_EQ(ut_report_test::xml_root_if_well_formed(svg), "svg");
    EXPECT_NE(svg.find("width=\"900"), std::string::npos);
    // The checker itself must reject broken XML, or the assertion above proves nothing.
    EXPECT_EQ(ut_report_test::xml_root_if_well_formed("<svg><g></svg>"), "");
    EXPECT_EQ(ut_report_test::xml_root_if_well_formed(svg.substr(0, svg.size() / 2)), "");
}

TEST(StanfordFiles, RegionCsvAndJsonMatchARecountOfTheInput) {
    const std::string dir = ut_report_test::make_temp_dir("recount");
    std::vector<ErrorPlPair> pairs = random_pairs(11, 4000);
    // Plus points exactly on every boundary and past the axes, where a slip would show.
    for (const ErrorPlPair &p :
         std::vector<ErrorPlPair>{{10, 10}, {40, 10}, {10, 40}, {40, 40}, {45, 45}, {90, 70}})
        pairs.push_back(p);
    ut_report::StanfordOptions opt;
    opt.alert_limit_m = kAlM;
    ut_report::write_stanford(pairs, opt, dir + "/rc");

    // The recount, from the definitions as sentences: available when PL < AL; there the
    // bound holds only when PE < PL, and the error is hazardous when PE >= AL.
    long long nominal = 0, mi = 0, hmi = 0, unavailable = 0, unavailable_mi = 0;
    for (const ErrorPlPair &p : pairs) {
        const bool available = p.pl_m < kAlM;
        const bool bound_holds = available ? p.error_m < p.pl_m : p.error_m <= p.pl_m;
        if (!available)
            (bound_holds ? unavailable : unavailable_mi) += 1;
        else if (p.error_m >= kAlM)
            hmi += 1;
        else
            (bound_holds ? nominal : mi) += 1;
    }
    const auto rows = read_regions_csv(dir + "/rc_regions.csv");
    const std::vector<std::pair<std::string, long long>> expected = {
        {"nominal", nominal},
        {"mi", mi},
        {"hmi", hmi},
        {"unavailable", unavailable},
        {"unavailable_mi", unavailable_mi},
        {"total", static_cast<long long>(pairs.size())}};
    EXPECT_EQ(rows, expected);
    EXPECT_GT(nominal, 0);
    EXPECT_GT(mi, 0);
    EXPECT_GT(unavailable, 0);

    const std::string json = ut_report_test::read_text(dir + "/rc_regions.json");
    EXPECT_NE(json.find("\"hmi\": {\"count\": " + std::to_string(hmi) + ","), std::string::npos) << json;
    EXPECT_NE(json.find("\"epochs\": " + std::to_string(pairs.size())), std::string::npos);
}

TEST(StanfordFiles, InvalidOptionsAreRefused) {
    const std::string dir = ut_report_test::make_temp_dir("invalid");
    ut_report::StanfordOptions opt;
    opt.bin_m = 0.0;
    EXPECT_THROW(ut_report::write_stanford({}, opt, dir + "/x"), std::runtime_error);
    opt.bin_m = 0.5;
    opt.alert_limit_m = -1.0;
    EXPECT_THROW(ut_report::write_stanford({}, opt, dir + "/x"), std::runtime_error);
    EXPECT_FALSE(ut_report_test::file_exists(dir + "/x.png"));
}

TEST(StanfordFiles, AxisRangeTooSmallForTheAlIsWidenedWithAWarning) {
    const std::string dir = ut_report_test::make_temp_dir("range");
    ut_report::StanfordOptions opt;
    opt.alert_limit_m = 50.0;
    opt.axis_max_m = 30.0;
    const ut_report::StanfordResult r = ut_report::write_stanford({{1.0, 2.0}}, opt, dir + "/x");
    EXPECT_GE(r.axis_max_m, 60.0);
    EXPECT_EQ(r.warnings.size(), 1u);
}

TEST(Percentile, LinearInterpolationBetweenClosestRanks) {
    // Sorted 1 2 3 4 10: rank h = p/100 * 4.
    const std::vector<double> v = {10, 3, 1, 4, 2};
    EXPECT_DOUBLE_EQ(ut_report::percentile(v, 50), 3.0);   // h = 2
    EXPECT_DOUBLE_EQ(ut_report::percentile(v, 68), 3.72);  // h = 2.72: 3 + 0.72 * 1
    EXPECT_DOUBLE_EQ(ut_report::percentile(v, 95), 8.8);   // h = 3.8: 4 + 0.8 * 6
    EXPECT_DOUBLE_EQ(ut_report::percentile(v, 100), 10.0);
    EXPECT_TRUE(std::isnan(ut_report::percentile({}, 50)));
}

}  // namespace

TEST(StanfordFiles, AutomaticRangeOfAWideSpreadWidensTheBinInsteadOfFailing) {
    // The Berlin replay's standard mode reaches kilometres: 0.5 m bins would need far
    // more than 4000 per axis.
    const std::string dir = ut_report_test::make_temp_dir("autorange");
    std::vector<ErrorPlPair> pairs;
    for (int i = 0; i < 1000; ++i) pairs.push_back({5.0 * i, 6.0 * i});  // up to 5994 m
    ut_report::StanfordOptions opt;
    opt.axis_max_m = 0.0;  // auto
    opt.bin_m = 0.5;
    const ut_report::StanfordResult r = ut_report::write_stanford(pairs, opt, dir + "/x");
    // 99.9th percentile of max(PE, PL): 5988.006 m, times 1.05 = 6287 m, rounded up to a nice value.
    EXPECT_GE(r.axis_max_m, 6287.0);
    EXPECT_LE(r.axis_max_m / r.bin_m, 1000.0 + 1e-9);
    EXPECT_GT(r.bin_m, 0.5);
    EXPECT_EQ(r.counts.total(), 1000);
    EXPECT_TRUE(ut_report_test::file_exists(dir + "/x.png"));
    EXPECT_NE(ut_report_test::read_text(dir + "/x_regions.json").find("\"bin_m\": " +
                                                                       ut_report::format_fixed(r.bin_m, 3)),
              std::string::npos);
    // A range and a bin both given explicitly stay the user's to fix.
    opt.axis_max_m = 10000.0;
    EXPECT_THROW(ut_report::write_stanford(pairs, opt, dir + "/y"), std::runtime_error);
}

TEST(StanfordFiles, OutputsThatAreNotRegularFilesAreRefused) {
    const std::string dir = ut_report_test::make_temp_dir("devout");
    ut_report::StanfordOptions opt;
    // "/dev/null" as a stem would write /dev/null.png: a folder named like the PNG instead.
    ASSERT_EQ(::mkdir((dir + "/x.png").c_str(), 0700), 0);
    EXPECT_THROW(ut_report::write_stanford({{1.0, 2.0}}, opt, dir + "/x"), std::runtime_error);
    EXPECT_THROW(ut_report::write_file_atomic("/dev/null", "x"), std::runtime_error);
    struct stat st {};
    ASSERT_EQ(::lstat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
}
