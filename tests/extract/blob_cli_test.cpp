// utrench-extract --blob and utrench-map-blob: the blob is written beside the map, opens with
// ut_map_from_blob and answers as ut_map_open on the map; bad paths are refused with a clear
// message and exit status 1 before any work, leaving no partial or temp file; the converter
// writes the same bytes as --blob.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "scene.hpp"
#include "urbantrench/extract/extract.hpp"
#include "urbantrench/ut.h"

using namespace ut_test;

namespace {

int run_map_blob(const std::string &args, std::string *output) { return run_tool(UT_MAP_BLOB_EXE, args, output); }

class ExtractBlob : public ::testing::Test {
  protected:
    TempDir dir;
    std::string roads, buildings;

    void SetUp() override {
        roads = dir.file("roads.gpkg");
        buildings = dir.file("buildings.gpkg");
        write_roads(roads, {SceneRoad{{{0, 0}, {100, 0}, {200, 30}}}, SceneRoad{{{100, 0}, {100, 120}}}});
        write_buildings(buildings, {box(-20, 8, 90, 30, "21"), box(-20, -40, 220, -11, "15"), box(110, 8, 180, 40, "30")});
    }
    std::string inputs() const { return "--roads '" + roads + "' --buildings '" + buildings + "' -q"; }
    void expect_no_temp() const {
        for (const std::string &name : dir.list())
            EXPECT_TRUE(name.find(".tmp") == std::string::npos) << "left behind: " << name;
    }
};

std::vector<unsigned char> bytes_of(const std::string &path) {
    const std::string s = file_bytes(path);
    return std::vector<unsigned char>(s.begin(), s.end());
}

}  // namespace

TEST_F(ExtractBlob, WritesABlobThatAnswersAsTheMap) {
    const std::string map = dir.file("map.gpkg"), blob = dir.file("map.utb");
    std::string log;
    ASSERT_EQ(run_cli(inputs() + " -o '" + map + "' --blob '" + blob + "'", &log), 0) << log;
    const std::vector<unsigned char> b = bytes_of(blob);
    ASSERT_GT(b.size(), 128u);
    ut_map *from_file = nullptr, *from_blob = nullptr;
    ASSERT_EQ(ut_map_open(map.c_str(), &from_file), UT_OK);
    ASSERT_EQ(ut_map_from_blob(b.data(), b.size(), &from_blob), UT_OK);
    ut_map_info fi, bi;
    ut_map_info_get(from_file, &fi);
    ut_map_info_get(from_blob, &bi);
    EXPECT_GE(fi.num_arcs, 2);
    EXPECT_EQ(std::memcmp(&fi, &bi, sizeof fi), 0);
    // Matches over the scene's streets (its local frame is a UTM zone around the first road).
    int matched = 0;
    for (int i = 0; i < 400; ++i) {
        const double lat = fi.min_lat_deg + (fi.max_lat_deg - fi.min_lat_deg) * (i % 20) / 19.0;
        const double lon = fi.min_lon_deg + (fi.max_lon_deg - fi.min_lon_deg) * (i / 20) / 19.0;
        ut_match a, m;
        const ut_status sa = ut_map_match(from_file, lat, lon, i % 2 ? NAN : 45.0, 40.0, &a);
        ASSERT_EQ(sa, ut_map_match(from_blob, lat, lon, i % 2 ? NAN : 45.0, 40.0, &m));
        if (sa != UT_OK) continue;
        EXPECT_EQ(std::memcmp(&a, &m, sizeof a), 0);
        ++matched;
    }
    EXPECT_GT(matched, 100);
    // The header names the map file it was made from (SHA-256 at offset 96).
    const std::string sha = ut::extract::sha256_file(map);
    std::string in_blob;
    for (size_t i = 96; i < 128; ++i) {
        char hex[3];
        std::snprintf(hex, sizeof hex, "%02x", b[i]);
        in_blob += hex;
    }
    EXPECT_EQ(in_blob, sha);
    ut_map_close(from_file);
    ut_map_close(from_blob);
    expect_no_temp();

    // utrench-map-blob makes the same bytes from the map; --info reads them back.
    const std::string again = dir.file("again.utb");
    ASSERT_EQ(run_map_blob("'" + map + "' '" + again + "'", &log), 0) << log;
    EXPECT_NE(log.find("arcs"), std::string::npos) << log;
    EXPECT_EQ(bytes_of(again), b);
    ASSERT_EQ(run_map_blob("--info '" + again + "'", &log), 0) << log;
    EXPECT_NE(log.find("format 1.0"), std::string::npos) << log;
    EXPECT_NE(log.find(sha), std::string::npos) << log;
    expect_no_temp();
}

// Refused before the inputs are read (the inputs here are missing): exit 1, a message that
// names --blob and why, and neither the map nor the blob nor a temp file written.
TEST_F(ExtractBlob, BadBlobPathsAreRefusedBeforeAnyWork) {
    const std::string map = dir.file("map.gpkg");
    const std::string missing_inputs = "--roads '" + dir.file("none.gpkg") + "' --buildings '" + buildings + "' -q";
    const std::string folder = dir.file("folder");
    ASSERT_EQ(::mkdir(folder.c_str(), 0700), 0);
    const std::string fifo = dir.file("fifo.utb");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const struct {
        std::string path, message;
    } cases[] = {
        {dir.file("no/such/folder/map.utb"), "--blob"},
        {folder, "--blob"},
        {fifo, "refusing to replace"},
        {"/dev/null", "refusing to replace /dev/null"},
        {map, "--blob names another output"},
    };
    for (const auto &c : cases) {
        std::string log;
        EXPECT_EQ(run_cli(missing_inputs + " -o '" + map + "' --blob '" + c.path + "'", &log), 1) << c.path << ": " << log;
        EXPECT_NE(log.find(c.message), std::string::npos) << c.path << ": " << log;
        struct stat st {};
        EXPECT_NE(::stat(map.c_str(), &st), 0) << "a map was written for " << c.path;
    }
    struct stat st {};
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    expect_no_temp();
    std::string log;
    EXPECT_EQ(run_cli(inputs() + " -o '" + map + "' --blob", &log), 2) << log;
    EXPECT_NE(log.find("--blob needs a file name"), std::string::npos) << log;
}

TEST_F(ExtractBlob, TheConverterRefusesWhatIsNotAMap) {
    const std::string out = dir.file("out.utb");
    std::string log;
    // Not a GeoPackage: the SDK's reader says why; nothing written.
    EXPECT_EQ(run_map_blob("'" + roads + "' '" + out + "'", &log), 1) << log;
    EXPECT_NE(log.find("no blob written"), std::string::npos) << log;
    EXPECT_EQ(run_map_blob("'" + dir.file("missing.gpkg") + "' '" + out + "'", &log), 1) << log;
    EXPECT_NE(log.find("cannot read"), std::string::npos) << log;
    struct stat st {};
    EXPECT_NE(::stat(out.c_str(), &st), 0);
    // A bad output path, a bad command line.
    const std::string map = dir.file("map.gpkg");
    ASSERT_EQ(run_cli(inputs() + " -o '" + map + "'", &log), 0) << log;
    EXPECT_EQ(run_map_blob("'" + map + "' '" + dir.file("no/folder/x.utb") + "'", &log), 1) << log;
    EXPECT_NE(log.find("no blob written"), std::string::npos) << log;
    EXPECT_EQ(run_map_blob("'" + map + "'", &log), 2) << log;
    EXPECT_EQ(run_map_blob("--bogus", &log), 2) << log;
    // --info on what is not a blob.
    EXPECT_EQ(run_map_blob("--info '" + map + "'", &log), 1) << log;
    EXPECT_NE(log.find("not a UTB map blob"), std::string::npos) << log;
    expect_no_temp();
}
