// Writes the package consumer's map: a straight east-west street (arc 1) with facades below
// the antenna's line of sight to the satellites the consumer uses, and a parallel street
// 150 m north (arc 2), with the tests' GeoPackage writer (plain SQLite, not the SDK).
// Usage: ut_package_make_map OUT.gpkg
#include <cmath>
#include <cstdio>

#include "map/gpkg_test_writer.hpp"

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUT.gpkg\n", argv[0]);
        return 2;
    }
    // Must match tests/package/consumer/main.c.
    const double lat_deg = 48.8566, lon_deg = 2.3522, half_length_deg = 0.002;
    ut_test::TestArc street, north;
    street.arc_id = 1;
    street.source_id = 1001;
    street.points = {{lon_deg - half_length_deg, lat_deg}, {lon_deg + half_length_deg, lat_deg}};
    street.w_left_m = 10.0;
    street.w_right_m = 10.0;
    street.h_left_m = 2.0;  // 0.5 m above the 1.5 m antenna: line of sight above ~3 deg
    street.h_right_m = 2.0;
    north = street;
    north.arc_id = 2;
    north.source_id = 1002;
    const double north_deg = 150.0 / 111200.0;
    north.points = {{lon_deg - half_length_deg, lat_deg + north_deg}, {lon_deg + half_length_deg, lat_deg + north_deg}};
    const std::string err = ut_test::write_test_map(argv[1], {street, north});
    if (!err.empty()) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
    }
    return 0;
}
