// utrench-extract's output: only a regular file or a new name is replaced (a symlink to
// a file keeps being a link, its target gets the map), and a SIGINT/SIGTERM in the write
// phase leaves neither the temp map nor its journal behind.
#include <gtest/gtest.h>

#include <csignal>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>

#include "scene.hpp"

extern char **environ;

using namespace ut_test;

namespace {

class ExtractOutput : public ::testing::Test {
  protected:
    TempDir dir;
    std::string roads, buildings;

    void SetUp() override {
        roads = dir.file("roads.gpkg");
        buildings = dir.file("buildings.gpkg");
        write_roads(roads, {SceneRoad{{{0, 0}, {100, 0}}}});
        write_buildings(buildings, {box(-20, 8, 120, 30, "21"), box(-20, -40, 120, -11, "15")});
    }
    std::string inputs() const { return "--roads '" + roads + "' --buildings '" + buildings + "' -q"; }

    // A refused output: exit 1, the message says why, the path is what it was.
    void expect_refused(const std::string &out, mode_t type, const std::string &message_part) {
        std::string log;
        EXPECT_EQ(run_cli(inputs() + " -o '" + out + "'", &log), 1) << log;
        EXPECT_NE(log.find(message_part), std::string::npos) << log;
        struct stat st {};
        ASSERT_EQ(::lstat(out.c_str(), &st), 0) << out << " is gone";
        EXPECT_EQ(st.st_mode & S_IFMT, type) << out << " was replaced";
        for (const std::string &name : dir.list())
            EXPECT_TRUE(name.find(".tmp") == std::string::npos) << "left behind: " << name;
    }
};

}  // namespace

// Refused before the inputs are read: the run names /dev/null, not the missing input.
// (So this test cannot replace /dev/null even on an extractor that would, when run as
// root: that one fails on the missing input first.)
TEST_F(ExtractOutput, DevNullIsRefusedBeforeAnyWork) {
    std::string log;
    EXPECT_EQ(run_cli("--roads '" + dir.file("missing.gpkg") + "' --buildings '" + buildings + "' -o /dev/null", &log),
              1);
    EXPECT_NE(log.find("refusing to replace /dev/null"), std::string::npos) << log;
    struct stat st {};
    ASSERT_EQ(::lstat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST_F(ExtractOutput, FifoIsRefused) {
    const std::string fifo = dir.file("map.gpkg");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    expect_refused(fifo, S_IFIFO, "refusing to replace");
}

TEST_F(ExtractOutput, SocketIsRefused) {
    const std::string path = dir.file("sock.gpkg");
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    ASSERT_LT(path.size(), sizeof addr.sun_path);
    std::copy(path.begin(), path.end(), addr.sun_path);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr *>(&addr), sizeof addr), 0);
    expect_refused(path, S_IFSOCK, "refusing to replace");
    ::close(fd);
}

TEST_F(ExtractOutput, SymlinkToDevNullIsRefused) {
    const std::string link = dir.file("map.gpkg");
    ASSERT_EQ(::symlink("/dev/null", link.c_str()), 0);
    expect_refused(link, S_IFLNK, "refusing to replace");
}

TEST_F(ExtractOutput, SymlinkToAMapStaysALinkAndItsTargetIsReplaced) {
    const std::string target = dir.file("real.gpkg"), link = dir.file("map.gpkg");
    std::ofstream(target) << "an old map";
    ASSERT_EQ(::symlink("real.gpkg", link.c_str()), 0);
    std::string log;
    ASSERT_EQ(run_cli(inputs() + " -o '" + link + "'", &log), 0) << log;
    struct stat st {};
    ASSERT_EQ(::lstat(link.c_str(), &st), 0);
    EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the link was replaced by a file";
    const auto rows = read_arcs(target);
    ASSERT_EQ(rows.size(), 1u) << "the link's target is not the new map";
    EXPECT_NEAR(rows[0].w_left_m, 8.0, 1e-6);
    for (const std::string &name : dir.list())
        EXPECT_TRUE(name.find(".tmp") == std::string::npos) << "left behind: " << name;
}

namespace {

// A grid whose map takes a while to write (1,740 arcs), so that the test can catch the
// write phase: it stops the extractor as soon as the temp map exists, queues the
// signal, and lets it run on. Nothing here depends on how long anything takes.
class ExtractSignal : public ExtractOutput {
  protected:
    void SetUp() override {
        ExtractOutput::SetUp();
        std::vector<SceneRoad> grid;
        long long id = 1;
        for (int i = 0; i < 30; ++i) {
            SceneRoad ew{{}, "residential", "EW", id++}, ns{{}, "residential", "NS", id++};
            for (int k = 0; k < 30; ++k) {
                ew.pts.push_back({40.0 * k, 40.0 * i});
                ns.pts.push_back({40.0 * i, 40.0 * k});
            }
            grid.push_back(ew);
            grid.push_back(ns);
        }
        write_roads(roads, grid);
        write_buildings(buildings, {box(5, 5, 35, 35, "12"), box(45, 5, 75, 35, "18")});
    }

    // Runs the extractor into `out`, delivers `sig` while the temp map exists; returns
    // the wait status.
    int run_and_signal(const std::string &out, int sig) {
        const std::string prefix = ".map.gpkg.tmp";
        std::vector<std::string> args = {UT_EXTRACT_EXE, "--roads", roads, "--buildings", buildings,
                                         "-o",           out,      "-q",  "--threads",   "1"};
        std::vector<char *> argv;
        for (std::string &a : args) argv.push_back(&a[0]);
        argv.push_back(nullptr);
        pid_t pid = 0;
        if (::posix_spawn(&pid, UT_EXTRACT_EXE, nullptr, nullptr, argv.data(), environ) != 0) return -1;
        bool caught = false;
        for (;;) {
            int status = 0;
            if (::waitpid(pid, &status, WNOHANG) == pid) {
                ADD_FAILURE() << "the extractor ended before its write phase was seen";
                return status;
            }
            for (const std::string &name : dir.list())
                if (name.compare(0, prefix.size(), prefix) == 0) caught = true;
            if (caught) break;
            ::usleep(100);
        }
        ::kill(pid, SIGSTOP);
        bool still_writing = false;
        for (const std::string &name : dir.list())
            if (name.compare(0, prefix.size(), prefix) == 0) still_writing = true;
        ::kill(pid, sig);
        ::kill(pid, SIGCONT);
        int status = 0;
        ::waitpid(pid, &status, 0);
        EXPECT_TRUE(still_writing) << "the map was finished before the signal (the test caught nothing)";
        return status;
    }
};

}  // namespace

TEST_F(ExtractSignal, SigtermRemovesTheTempMapAndExits143) {
    const std::string out = dir.file("map.gpkg");
    std::ofstream(out) << "the old map";
    const int status = run_and_signal(out, SIGTERM);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    EXPECT_EQ(WEXITSTATUS(status), 143);
    EXPECT_EQ(file_bytes(out), "the old map");
    for (const std::string &name : dir.list())
        EXPECT_TRUE(name.find(".tmp") == std::string::npos) << "left behind: " << name;
}

TEST_F(ExtractSignal, SigintRemovesTheTempMapAndExits130) {
    const std::string out = dir.file("map.gpkg");
    const int status = run_and_signal(out, SIGINT);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    EXPECT_EQ(WEXITSTATUS(status), 130);
    EXPECT_FALSE(exists(out));
    for (const std::string &name : dir.list())
        EXPECT_TRUE(name.find(".tmp") == std::string::npos) << "left behind: " << name;
}
