// The error CDF plot: files, size, automatic axis end and the count of values past it.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cdf_plot.hpp"
#include "test_files.hpp"

namespace {

TEST(CdfPlot, WritesPngAndSvgAndCountsValuesPastTheAxis) {
    const std::string dir = ut_report_test::make_temp_dir("cdf");
    ut_report::CdfSeries a{"standard", {}}, b{"probabilistic", {}};
    for (int i = 0; i <= 100; ++i) a.values_m.push_back(i);  // 0..100 m
    b.values_m = {1.0, 2.0, 3.0, 250.0, std::nan("")};       // NaN ignored
    ut_report::CdfOptions opt;
    opt.width_px = 640;
    opt.height_px = 480;
    opt.credit = "credit";
    const ut_report::CdfResult r = ut_report::write_cdf_plot({a, b}, opt, dir + "/c.png", dir + "/c.svg");
    // Auto end: 1.2 x the larger 95th percentile, rounded up to a 1-1.5-2-2.5-3-4-5-6-8 step.
    // a: rank 0.95 * 100 = 95 -> 95 m; b (1 2 3 250): rank 2.85 -> 3 + 0.85 * 247 = 212.95 m;
    // 1.2 x 212.95 = 255.54 -> 300 m.
    EXPECT_DOUBLE_EQ(r.x_max_m, 300.0);
    ASSERT_EQ(r.beyond_axis.size(), 2u);
    EXPECT_EQ(r.beyond_axis[0], 0);
    EXPECT_EQ(r.beyond_axis[1], 0);
    const ut_report_test::PngHeader h = ut_report_test::read_png_header(dir + "/c.png");
    ASSERT_TRUE(h.valid);
    EXPECT_EQ(h.width, 640u);
    EXPECT_EQ(h.height, 480u);
    EXPECT_EQ(ut_report_test::xml_root_if_well_formed(ut_report_test::read_text(dir + "/c.svg")), "svg");

    opt.x_max_m = 50.0;
    const ut_report::CdfResult cut = ut_report::write_cdf_plot({a, b}, opt, dir + "/d.png", dir + "/d.svg");
    EXPECT_EQ(cut.beyond_axis[0], 50);  // 51..100 (50 itself is on the axis end)
    EXPECT_EQ(cut.beyond_axis[1], 1);   // 250
}

}  // namespace
