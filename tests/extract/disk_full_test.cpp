// utrench-extract on a "full disk": run under a file-size limit (RLIMIT_FSIZE, with SIGXFSZ
// ignored, so that a write past the limit fails with EFBIG as one past a full disk fails with
// ENOSPC, and no root is needed). Whatever write fails (the map's SQLite pages, the GeoTIFF
// height map, the JSON report, the UTB blob) the run must stop with exit 1 and a message
// that says what could not be written, leave every earlier output byte for byte as it was,
// and leave no temporary file behind. The limit is per file, so one limit makes the map
// fail (below its size) and another only the height map (above the map, below the raster):
// the latter checks that no output is put in place before every one of them is complete.
#include <gtest/gtest.h>

#include <csignal>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "scene.hpp"

using namespace ut_test;

namespace {

// Runs utrench-extract with `args` (argv words) under a file-size limit; output to `log`.
int run_limited(const std::vector<std::string> &args, rlim_t limit_bytes, const std::string &log) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        std::signal(SIGXFSZ, SIG_IGN);  // inherited through exec: writes fail with EFBIG instead
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
        struct rlimit rl {
            limit_bytes, limit_bytes
        };
        ::setrlimit(RLIMIT_FSIZE, &rl);
        std::vector<char *> argv;
        std::string exe = UT_EXTRACT_EXE;
        argv.push_back(&exe[0]);
        std::vector<std::string> copy = args;
        for (std::string &a : copy) argv.push_back(&a[0]);
        argv.push_back(nullptr);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    int status = 0;
    if (pid < 0 || ::waitpid(pid, &status, 0) != pid) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

class ExtractDiskFull : public ::testing::Test {
  protected:
    TempDir dir;
    std::string roads, buildings, map, report, height_map, blob;

    // A grid of streets between blocks: enough arcs for a map of some hundred kB.
    void write_scene(const std::string &height) {
        std::vector<SceneRoad> r;
        std::vector<SceneBuilding> b;
        long long id = 1;
        for (int i = 0; i <= 12; ++i) {
            r.push_back(SceneRoad{
                {{0, 40.0 * i}, {480, 40.0 * i}}, "residential", "east " + std::to_string(i), id++});
            r.push_back(SceneRoad{
                {{40.0 * i, 0}, {40.0 * i, 480}}, "residential", "north " + std::to_string(i), id++});
        }
        for (int i = 0; i < 12; ++i)
            for (int j = 0; j < 12; ++j)
                b.push_back(box(40.0 * i + 8, 40.0 * j + 8, 40.0 * i + 32, 40.0 * j + 32, height));
        write_roads(roads, r);
        write_buildings(buildings, b);
    }

    void SetUp() override {
        roads = dir.file("roads.gpkg");
        buildings = dir.file("buildings.gpkg");
        map = dir.file("map.gpkg");
        report = dir.file("report.json");
        height_map = dir.file("heights.tif");
        blob = dir.file("map.utb");
    }

    std::vector<std::string> args() const {
        return {"--roads",
                roads,
                "--buildings",
                buildings,
                "-o",
                map,
                "--report",
                report,
                "--blob",
                blob,
                "--height-map",
                height_map,
                "--height-map-cell-m",
                "0.1",
                "-q"};
    }

    long long size_of(const std::string &path) const {
        struct stat st {};
        return ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
    }
};

}  // namespace

TEST_F(ExtractDiskFull, AFailedWriteLeavesThePreviousOutputsAndNoTempFile) {
    write_scene("12");
    std::string log;
    ASSERT_EQ(run_limited(args(), RLIM_INFINITY, dir.file("first.log")), 0)
        << file_bytes(dir.file("first.log"));
    const std::string map_before = file_bytes(map), report_before = file_bytes(report),
                      heights_before = file_bytes(height_map), blob_before = file_bytes(blob);
    const long long map_bytes = size_of(map), heights_bytes = size_of(height_map);
    ASSERT_GT(map_bytes, 65536);
    ASSERT_GT(heights_bytes, map_bytes + 65536) << "the scene must make the raster the largest output";
    std::printf("outputs: map %lld B, height map %lld B, blob %lld B, report %lld B\n", map_bytes,
                heights_bytes, size_of(blob), size_of(report));

    write_scene("20");  // another map: a run that went through would change every output
    // Up to map_bytes - 1 the map fails; (map_bytes + heights_bytes) / 2 lets the map through,
    // not the height map: then the map must not be put in place either.
    const std::vector<long long> limits = {1024,          8192,          map_bytes / 4,
                                           map_bytes / 2, map_bytes - 1, (map_bytes + heights_bytes) / 2};
    for (const long long limit : limits) {
        SCOPED_TRACE("file size limit " + std::to_string(limit) + " B");
        const std::string run_log = dir.file("run.log");
        EXPECT_EQ(run_limited(args(), static_cast<rlim_t>(limit), run_log), 1);
        const std::string msg = file_bytes(run_log);
        EXPECT_TRUE(msg.find("disk full") != std::string::npos || msg.find("too large") != std::string::npos)
            << "no clear message: " << msg;
        EXPECT_EQ(msg.find("was written"), std::string::npos) << "an output was put in place: " << msg;
        EXPECT_TRUE(file_bytes(map) == map_before) << "the previous map changed";
        EXPECT_TRUE(file_bytes(report) == report_before) << "the previous report changed";
        EXPECT_TRUE(file_bytes(height_map) == heights_before) << "the previous height map changed";
        EXPECT_TRUE(file_bytes(blob) == blob_before) << "the previous blob changed";
        for (const std::string &name : dir.list())
            EXPECT_TRUE(name.find(".tmp") == std::string::npos && name.find("-journal") == std::string::npos)
                << "left behind: " << name;
    }
    // With room for everything the same run goes through and replaces all four.
    ASSERT_EQ(run_limited(args(), static_cast<rlim_t>(4 * heights_bytes), dir.file("last.log")), 0)
        << file_bytes(dir.file("last.log"));
    EXPECT_FALSE(file_bytes(map) == map_before);
    EXPECT_FALSE(file_bytes(height_map) == heights_before);
    EXPECT_FALSE(file_bytes(report) == report_before);
    EXPECT_FALSE(file_bytes(blob) == blob_before);
}
