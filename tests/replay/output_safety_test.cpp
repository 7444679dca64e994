// utrench-replay's output folder: written as one unit (two runs into one -o never mix),
// a SIGTERM mid-run leaves no temp and the earlier folder as it was, and a folder or a
// path that is not an earlier output is refused. Runs on RTKLIB's small 2005 GPS pair.
#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "replay_test_util.hpp"
#include "common/data_dir.hpp"

extern char **environ;

using namespace ut_test;

namespace {

std::string corpus(const std::string &name) {
    return ut_test::data_dir() + "/rinex-corpus/" + name;
}

std::vector<std::string> list_dir(const std::string &dir) {
    std::vector<std::string> names;
    if (DIR *d = opendir(dir.c_str())) {
        while (const dirent *e = readdir(d)) {
            const std::string n = e->d_name;
            if (n != "." && n != "..") names.push_back(n);
        }
        closedir(d);
    }
    std::sort(names.begin(), names.end());
    return names;
}

// Starts utrench-replay on the corpus pair with an elevation mask (which changes every
// output file), stdout/stderr to /dev/null; returns the pid.
pid_t start_replay(const std::string &out, const std::string &mask_deg) {
    const std::string obs = corpus("07590920.05o"), nav = corpus("07590920.05n");
    std::vector<std::string> args = {UT_REPLAY_EXE, "--obs", obs,      "--nav",        nav, "--mode", "standard",
                                     "--no-progress", "--quiet", "--elevation-mask-deg", mask_deg, "-o", out};
    std::vector<char *> argv;
    for (auto &a : args) argv.push_back(&a[0]);
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    if (posix_spawn(&pid, UT_REPLAY_EXE, &fa, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
    return pid;
}

int wait_exit(pid_t pid) {
    int status = 0;
    if (waitpid(pid, &status, 0) != pid) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 1000 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// name -> content of every regular file of a folder.
std::map<std::string, std::string> snapshot(const std::string &dir) {
    std::map<std::string, std::string> files;
    for (const auto &n : list_dir(dir)) files[n] = read_text(dir + "/" + n);
    return files;
}

class ReplayOutputSafety : public ::testing::Test {
  protected:
    void SetUp() override {
        if (!file_exists(corpus("07590920.05o"))) GTEST_SKIP() << "rinex corpus not found under UT_DATA_DIR";
        dir_ = make_temp_dir("replaysafe");
        ASSERT_FALSE(dir_.empty());
    }
    void TearDown() override {
        if (!dir_.empty()) run_command("rm -rf '" + dir_ + "'");
    }
    std::string dir_;
};

TEST_F(ReplayOutputSafety, TwoConcurrentRunsIntoOneFolderLeaveTheFilesOfOne) {
    ASSERT_EQ(wait_exit(start_replay(dir_ + "/a", "5")), 0);
    ASSERT_EQ(wait_exit(start_replay(dir_ + "/b", "30")), 0);
    const auto a = snapshot(dir_ + "/a"), b = snapshot(dir_ + "/b");
    ASSERT_GE(a.size(), 6u);
    ASSERT_NE(a.at("epochs.csv"), b.at("epochs.csv"));
    ASSERT_NE(a.at("track_standard.geojson"), b.at("track_standard.geojson"));
    const std::string out = dir_ + "/c";
    for (int round = 0; round < 3; ++round) {
        const pid_t p1 = start_replay(out, "5"), p2 = start_replay(out, "30");
        ASSERT_GT(p1, 0);
        ASSERT_GT(p2, 0);
        EXPECT_EQ(wait_exit(p1), 0);
        EXPECT_EQ(wait_exit(p2), 0);
        const auto c = snapshot(out);
        EXPECT_TRUE(c == a || c == b) << "round " << round << ": the folder mixes the files of both runs";
        EXPECT_EQ(list_dir(dir_), (std::vector<std::string>{"a", "b", "c"})) << "round " << round;
    }
}

TEST_F(ReplayOutputSafety, SigtermMidRunLeavesNoTempAndTheEarlierFolder) {
    const std::string out = dir_ + "/o";
    ASSERT_EQ(wait_exit(start_replay(out, "5")), 0);
    const auto before = snapshot(out);
    const pid_t pid = start_replay(out, "30");
    ASSERT_GT(pid, 0);
    // Kill it once its temporary output exists, wherever it is written.
    bool seen_temp = false;
    for (int i = 0; i < 4000 && !seen_temp; ++i) {
        for (const auto &n : list_dir(dir_))
            if (n != "o") seen_temp = true;
        for (const auto &n : list_dir(out))
            if (n[0] == '.' && n != ".urbantrench-output") seen_temp = true;
        if (!seen_temp) std::this_thread::sleep_for(std::chrono::microseconds(250));
    }
    ASSERT_TRUE(seen_temp) << "the run wrote no temporary output";
    ASSERT_EQ(kill(pid, SIGTERM), 0);
    EXPECT_EQ(wait_exit(pid), 143);
    EXPECT_EQ(list_dir(dir_), std::vector<std::string>{"o"});
    EXPECT_TRUE(snapshot(out) == before) << "the earlier output changed";
}

TEST_F(ReplayOutputSafety, RefusesFoldersAndPathsThatAreNotEarlierOutputs) {
    const std::string mine = dir_ + "/mine";
    ASSERT_EQ(mkdir(mine.c_str(), 0700), 0);
    { std::ofstream(mine + "/notes.txt") << "keep me"; }
    const std::string cmd = std::string("'") + UT_REPLAY_EXE + "' --obs '" + corpus("07590920.05o") +
                            "' --nav '" + corpus("07590920.05n") + "' --mode standard --no-progress --quiet -o ";
    EXPECT_EQ(run_command(cmd + "'" + mine + "' 2> '" + dir_ + "/err'"), 2);
    EXPECT_NE(read_text(dir_ + "/err").find("marker"), std::string::npos) << read_text(dir_ + "/err");
    EXPECT_EQ(list_dir(mine), std::vector<std::string>{"notes.txt"});
    EXPECT_EQ(read_text(mine + "/notes.txt"), "keep me");
    ASSERT_EQ(mkfifo((dir_ + "/fifo").c_str(), 0600), 0);
    EXPECT_EQ(run_command(cmd + "'" + dir_ + "/fifo' 2> /dev/null"), 2);
    EXPECT_EQ(run_command(cmd + "/dev/null 2> /dev/null"), 2);
    struct stat st {};
    ASSERT_EQ(lstat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
}

}  // namespace
