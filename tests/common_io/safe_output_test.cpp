// The safe-output module: which paths may be replaced, atomic files and folders, and the
// signal cleanup, each checked on the file system itself.
#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include "urbantrench_tools/safe_output.hpp"

namespace {

using ut::io::AtomicDir;
using ut::io::AtomicFile;
using ut::io::check_output_dir;
using ut::io::check_output_path;

class SafeOutput : public ::testing::Test {
  protected:
    void SetUp() override {
        char tmpl[] = "/tmp/ut_safeio_XXXXXX";
        ASSERT_NE(mkdtemp(tmpl), nullptr);
        dir_ = tmpl;
    }
    void TearDown() override { ut::io::remove_tree(dir_); }
    std::string p(const std::string &name) const { return dir_ + "/" + name; }
    std::string dir_;
};

std::string slurp(const std::string &path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void spit(const std::string &path, const std::string &text) { std::ofstream(path) << text; }

std::vector<std::string> entries(const std::string &dir) {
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

bool is_symlink(const std::string &path) {
    struct stat st {};
    return lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

TEST_F(SafeOutput, NewNameAndRegularFileMayBeReplaced) {
    std::string target;
    EXPECT_EQ(check_output_path(p("new.csv"), &target), "");
    EXPECT_EQ(target, p("new.csv"));
    spit(p("old.csv"), "x");
    EXPECT_EQ(check_output_path(p("old.csv"), &target), "");
    EXPECT_EQ(target, p("old.csv"));
}

TEST_F(SafeOutput, DevicesFifosSocketsAndFoldersAreRefused) {
    EXPECT_NE(check_output_path("/dev/null", nullptr).find("character device"), std::string::npos);
    ASSERT_EQ(mkfifo(p("fifo").c_str(), 0600), 0);
    EXPECT_NE(check_output_path(p("fifo"), nullptr).find("FIFO"), std::string::npos);
    const int s = socket(AF_UNIX, SOCK_STREAM, 0);
    ASSERT_GE(s, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", p("sock").c_str());
    ASSERT_EQ(bind(s, reinterpret_cast<sockaddr *>(&addr), sizeof addr), 0);
    EXPECT_NE(check_output_path(p("sock"), nullptr).find("socket"), std::string::npos);
    close(s);
    ASSERT_EQ(mkdir(p("sub").c_str(), 0700), 0);
    EXPECT_NE(check_output_path(p("sub"), nullptr).find("directory"), std::string::npos);
    EXPECT_NE(check_output_path(p("new/"), nullptr), "");
    EXPECT_NE(check_output_path(p("missing/out.csv"), nullptr).find("missing"), std::string::npos);
}

TEST_F(SafeOutput, SymlinksResolveToTheirFinalTarget) {
    spit(p("real.csv"), "old");
    ASSERT_EQ(symlink("real.csv", p("link1").c_str()), 0);
    ASSERT_EQ(symlink(p("link1").c_str(), p("link2").c_str()), 0);
    std::string target;
    EXPECT_EQ(check_output_path(p("link2"), &target), "");
    EXPECT_EQ(target, dir_ + "/real.csv");
    // A dangling link into an existing folder: the new file appears at the link's target.
    ASSERT_EQ(symlink("future.csv", p("dangling").c_str()), 0);
    EXPECT_EQ(check_output_path(p("dangling"), &target), "");
    EXPECT_EQ(target, dir_ + "/future.csv");
    // Dangling into a missing folder, to a device, to a folder, or a loop: refused.
    ASSERT_EQ(symlink("nowhere/x.csv", p("dangling_dir").c_str()), 0);
    EXPECT_NE(check_output_path(p("dangling_dir"), nullptr), "");
    ASSERT_EQ(symlink("/dev/null", p("to_null").c_str()), 0);
    EXPECT_NE(check_output_path(p("to_null"), nullptr).find("character device"), std::string::npos);
    ASSERT_EQ(mkdir(p("d").c_str(), 0700), 0);
    ASSERT_EQ(symlink("d", p("to_dir").c_str()), 0);
    EXPECT_NE(check_output_path(p("to_dir"), nullptr).find("directory"), std::string::npos);
    ASSERT_EQ(symlink("loop_b", p("loop_a").c_str()), 0);
    ASSERT_EQ(symlink("loop_a", p("loop_b").c_str()), 0);
    EXPECT_NE(check_output_path(p("loop_a"), nullptr).find("levels"), std::string::npos);
}

TEST_F(SafeOutput, AtomicFileReplacesAtTheLinkTargetAndKeepsTheLink) {
    spit(p("real.csv"), "old");
    ASSERT_EQ(chmod(p("real.csv").c_str(), 0640), 0);
    ASSERT_EQ(symlink("real.csv", p("link.csv").c_str()), 0);
    AtomicFile out;
    ASSERT_EQ(out.open(p("link.csv")), "");
    EXPECT_EQ(out.temp_path(), dir_ + "/.real.csv.tmp" + std::to_string(getpid()));
    out.stream() << "new";
    EXPECT_EQ(slurp(p("real.csv")), "old");  // nothing visible before commit()
    ASSERT_EQ(out.commit(), "");
    EXPECT_TRUE(is_symlink(p("link.csv")));
    EXPECT_EQ(slurp(p("link.csv")), "new");
    struct stat st {};
    ASSERT_EQ(stat(p("real.csv").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0640u);
    EXPECT_EQ(entries(dir_), (std::vector<std::string>{"link.csv", "real.csv"}));
}

TEST_F(SafeOutput, AtomicFileWithoutCommitLeavesTheTargetAndNoTemp) {
    spit(p("keep.csv"), "precious");
    {
        AtomicFile out;
        ASSERT_EQ(out.open(p("keep.csv")), "");
        out.stream() << "half";
        spit(out.temp_path() + "-journal", "j");  // a companion a writer may leave
    }
    EXPECT_EQ(slurp(p("keep.csv")), "precious");
    EXPECT_EQ(entries(dir_), std::vector<std::string>{"keep.csv"});
    AtomicFile refused;
    EXPECT_NE(refused.open("/dev/null"), "");
}

// A child writes an AtomicFile and an AtomicDir and is killed mid-write; what it leaves
// behind and its exit status are the parent's to check.
void kill_child_mid_write(const std::string &dir, size_t entries_before, int sig, int *status) {
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        close(ready[0]);
        ut::io::install_signal_cleanup();
        AtomicFile out;
        AtomicDir folder;
        if (!out.open(dir + "/out.csv").empty() || !folder.open(dir + "/run").empty()) _exit(3);
        std::ofstream(out.temp_path() + "-journal") << "j";
        if (mkdir(folder.path_for("tracks").c_str(), 0700) != 0) _exit(4);
        std::ofstream(folder.path_for("tracks/a.geojson")) << "{}";
        out.stream() << "first row\n" << std::flush;
        if (write(ready[1], "r", 1) != 1) _exit(5);
        for (;;) out.stream() << "another row of a long output\n";
    }
    close(ready[1]);
    char c = 0;
    ASSERT_EQ(read(ready[0], &c, 1), 1);
    close(ready[0]);
    // Both temps exist now, so their removal below is the handler's doing.
    EXPECT_EQ(entries(dir).size(), entries_before + 3);
    ASSERT_EQ(kill(child, sig), 0);
    ASSERT_EQ(waitpid(child, status, 0), child);
}

TEST_F(SafeOutput, SigtermRemovesTheTempsAndExitsWith143) {
    int status = 0;
    kill_child_mid_write(dir_, 0, SIGTERM, &status);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 143);
    EXPECT_EQ(entries(dir_), std::vector<std::string>{});
}

TEST_F(SafeOutput, SigintRemovesTheTempsAndExitsWith130) {
    spit(p("out.csv"), "earlier");
    int status = 0;
    kill_child_mid_write(dir_, 1, SIGINT, &status);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130);
    EXPECT_EQ(entries(dir_), std::vector<std::string>{"out.csv"});
    EXPECT_EQ(slurp(p("out.csv")), "earlier");
}

TEST_F(SafeOutput, AtomicDirReplacesOnlyItsOwnFolders) {
    AtomicDir first;
    ASSERT_EQ(first.open(p("run")), "");
    spit(first.path_for("a.csv"), "1");
    EXPECT_EQ(entries(dir_).size(), 1u);  // only the temp folder
    ASSERT_EQ(first.commit(), "");
    EXPECT_EQ(entries(p("run")), (std::vector<std::string>{".urbantrench-output", "a.csv"}));

    AtomicDir second;
    ASSERT_EQ(second.open(p("run/")), "");
    spit(second.path_for("b.csv"), "2");
    ASSERT_EQ(second.commit(), "");
    EXPECT_EQ(entries(p("run")), (std::vector<std::string>{".urbantrench-output", "b.csv"}));
    EXPECT_EQ(entries(dir_), std::vector<std::string>{"run"});

    ASSERT_EQ(mkdir(p("mine").c_str(), 0700), 0);
    spit(p("mine/thesis.tex"), "years of work");
    AtomicDir refused;
    EXPECT_NE(refused.open(p("mine")).find("marker"), std::string::npos);
    EXPECT_EQ(slurp(p("mine/thesis.tex")), "years of work");
    ASSERT_EQ(symlink("run", p("run_link").c_str()), 0);
    EXPECT_NE(check_output_dir(p("run_link")), "");
    spit(p("file"), "x");
    EXPECT_NE(check_output_dir(p("file")), "");
    EXPECT_NE(check_output_dir("/dev/null"), "");
    // An empty folder (made by the user for the run) is accepted.
    ASSERT_EQ(mkdir(p("empty").c_str(), 0700), 0);
    EXPECT_EQ(check_output_dir(p("empty")), "");
}

TEST_F(SafeOutput, TwoConcurrentRunsLeaveTheWholeFolderOfOne) {
    // Each run writes files whose content is its id; a mixed folder would hold both ids.
    constexpr int kRounds = 8;
    for (int round = 0; round < kRounds; ++round) {
        const std::string out = p("out");
        pid_t kids[2];
        for (int id = 0; id < 2; ++id) {
            kids[id] = fork();
            ASSERT_GE(kids[id], 0);
            if (kids[id] == 0) {
                for (int rep = 0; rep < 4; ++rep) {
                    AtomicDir folder;
                    if (!folder.open(out).empty()) _exit(10);
                    for (int f = 0; f < 6; ++f)
                        std::ofstream(folder.path_for("f" + std::to_string(f) + ".csv")) << id;
                    if (!folder.commit().empty()) _exit(11);
                }
                _exit(0);
            }
        }
        for (const pid_t kid : kids) {
            int status = 0;
            ASSERT_EQ(waitpid(kid, &status, 0), kid);
            ASSERT_TRUE(WIFEXITED(status));
            EXPECT_EQ(WEXITSTATUS(status), 0) << "round " << round;
        }
        std::set<std::string> ids;
        const auto names = entries(out);
        ASSERT_EQ(names.size(), 7u) << "round " << round;
        for (const auto &n : names)
            if (n != ".urbantrench-output") ids.insert(slurp(out + "/" + n));
        EXPECT_EQ(ids.size(), 1u) << "round " << round;
        EXPECT_EQ(entries(dir_), std::vector<std::string>{"out"}) << "round " << round;
    }
}

}  // namespace
