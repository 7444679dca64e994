#include "urbantrench_tools/safe_output.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <mutex>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace ut::io {

const char *const kOutputMarker = ".urbantrench-output";

namespace {

std::string errno_text(int err) { return std::strerror(err); }

std::string kind_of(mode_t mode) {
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

std::string strip_trailing_slashes(std::string p) {
    while (p.size() > 1 && p.back() == '/') p.pop_back();
    return p;
}

std::string dir_of(const std::string &path) {
    const auto slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

std::string base_of(const std::string &path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string temp_sibling(const std::string &target, const std::string &suffix) {
    const auto slash = target.find_last_of('/');
    const std::string dir = slash == std::string::npos ? std::string() : target.substr(0, slash + 1);
    return dir + "." + base_of(target) + ".tmp" + std::to_string(static_cast<long>(getpid())) + suffix;
}

// A new name is only writable in an existing folder.
std::string check_parent(const std::string &path, const std::string &shown) {
    const std::string parent = dir_of(path);
    struct stat st {};
    if (stat(parent.c_str(), &st) != 0)
        return "cannot write " + shown + ": folder " + parent + ": " + errno_text(errno);
    if (!S_ISDIR(st.st_mode)) return "cannot write " + shown + ": " + parent + " is not a folder";
    return "";
}

// 0, or the errno of a failed fsync or close: a file system that allocates late (delayed
// allocation, NFS) reports a full disk there, not at write().
int fsync_path(const std::string &path, int flags) {
    const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
    if (fd < 0) return 0;                                     // nothing to flush that we could reach
    int err = fsync(fd) == 0 || errno == EINVAL ? 0 : errno;  // EINVAL: a folder that cannot be synced
    if (close(fd) != 0 && err == 0) err = errno;
    return err;
}

// ---- the registry read by the signal handlers ----
enum : int { kFree = 0, kBusy = 1, kFile = 2, kDir = 3 };
struct Slot {
    std::atomic<int> state{kFree};
    char path[kMaxTempPathChars];
};
Slot g_slots[kMaxTemps];
std::mutex g_registry_mutex;
static_assert(std::atomic<int>::is_always_lock_free, "the handler reads the states");

bool register_as(const std::string &path, int kind) {
    if (path.empty() || path.size() >= static_cast<size_t>(kMaxTempPathChars)) return false;
    std::lock_guard<std::mutex> lock(g_registry_mutex);
    for (auto &slot : g_slots) {
        if (slot.state.load() != kFree) continue;
        slot.state.store(kBusy);  // the handler skips a slot being filled
        std::memcpy(slot.path, path.c_str(), path.size() + 1);
        slot.state.store(kind);
        return true;
    }
    return false;
}

// Async-signal-safe: no allocation, only system calls on stack buffers.
size_t c_len(const char *s) {
    size_t n = 0;
    while (s[n] != '\0') ++n;
    return n;
}

void unlink_with_companions(const char *path) {
    (void)unlink(path);
    static const char *const kCompanions[] = {"-journal", "-wal", "-shm"};
    char buf[kMaxTempPathChars + 16];
    const size_t n = c_len(path);
    if (n >= static_cast<size_t>(kMaxTempPathChars)) return;
    for (const char *suffix : kCompanions) {
        std::memcpy(buf, path, n);
        const size_t m = c_len(suffix);
        std::memcpy(buf + n, suffix, m + 1);
        (void)unlink(buf);
    }
}

struct LinuxDirent64 {
    unsigned long long d_ino;
    long long d_off;
    unsigned short d_reclen;
    unsigned char d_type;
    char d_name[1];
};

// Removes what `dirfd` holds (depth-limited), with getdents64 rather than readdir,
// which may allocate and so is not safe in a signal handler.
bool empty_dir_at(int dirfd, int depth) {
    if (depth > 32) return false;
    alignas(8) char buf[4096];
    bool ok = true;
    for (;;) {
        const long n = syscall(SYS_getdents64, dirfd, buf, sizeof buf);
        if (n <= 0) break;
        bool removed_any = false;
        for (long off = 0; off < n;) {
            LinuxDirent64 entry;
            std::memcpy(&entry, buf + off, offsetof(LinuxDirent64, d_name));
            const char *name = buf + off + offsetof(LinuxDirent64, d_name);
            off += entry.d_reclen;
            if (name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0'))) continue;
            if (unlinkat(dirfd, name, 0) == 0) {
                removed_any = true;
                continue;
            }
            if (errno != EISDIR && errno != EPERM) {
                ok = false;
                continue;
            }
            const int child = openat(dirfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
            if (child < 0) {
                ok = false;
                continue;
            }
            ok = empty_dir_at(child, depth + 1) && ok;
            close(child);
            if (unlinkat(dirfd, name, AT_REMOVEDIR) == 0) removed_any = true;
            else ok = false;
        }
        // Entries were removed under the reader: start over from the beginning.
        if (removed_any) (void)lseek(dirfd, 0, SEEK_SET);
        else break;
    }
    return ok;
}

bool remove_tree_c(const char *path) {
    const int fd = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return errno == ENOENT;
    (void)empty_dir_at(fd, 0);
    close(fd);
    return rmdir(path) == 0 || errno == ENOENT;
}

void remove_all_slots() {
    for (auto &slot : g_slots) {
        const int kind = slot.state.load();
        if (kind == kFile) unlink_with_companions(slot.path);
        else if (kind == kDir) (void)remove_tree_c(slot.path);
    }
}

extern "C" void ut_io_cleanup_handler(int sig) {
    remove_all_slots();
    _exit(128 + sig);
}

}  // namespace

std::string check_output_path(const std::string &path_in, std::string *target) {
    if (path_in.empty()) return "empty output path";
    if (path_in.back() == '/') return "output path " + path_in + " names a folder, not a file";
    std::string path = path_in;
    for (int hops = 0; hops < 40; ++hops) {
        struct stat st {};
        if (lstat(path.c_str(), &st) != 0) {
            if (errno != ENOENT) return "cannot write " + path_in + ": " + errno_text(errno);
            if (auto err = check_parent(path, path == path_in ? path_in : path_in + " (link to " + path + ")");
                !err.empty())
                return err;
            if (target) *target = path;
            return "";
        }
        if (S_ISREG(st.st_mode)) {
            if (target) *target = path;
            return "";
        }
        if (!S_ISLNK(st.st_mode)) {
            if (path == path_in) return "refusing to replace " + path_in + ": it is " + kind_of(st.st_mode);
            return "refusing to replace " + path_in + ": it links to " + path + ", " + kind_of(st.st_mode);
        }
        std::string link(static_cast<size_t>(st.st_size > 0 ? st.st_size : 255) + 1, '\0');
        const ssize_t n = readlink(path.c_str(), &link[0], link.size());
        if (n < 0) return "cannot read link " + path + ": " + errno_text(errno);
        link.resize(static_cast<size_t>(n));
        if (link.empty()) return "refusing to replace " + path_in + ": empty link";
        if (link.back() == '/')
            return "refusing to replace " + path_in + ": it links to " + link + ", a folder name";
        path = link.front() == '/' ? link : dir_of(path) + "/" + link;
    }
    return "refusing to replace " + path_in + ": too many levels of links";
}

std::string check_output_dir(const std::string &path_in) {
    if (path_in.empty()) return "empty output folder path";
    const std::string path = strip_trailing_slashes(path_in);
    struct stat st {};
    if (lstat(path.c_str(), &st) != 0) {
        if (errno != ENOENT) return "cannot write " + path + ": " + errno_text(errno);
        return check_parent(path, path);
    }
    if (S_ISLNK(st.st_mode)) return "refusing to replace output folder " + path + ": it is a symbolic link";
    if (!S_ISDIR(st.st_mode)) return "refusing to replace " + path + " by a folder: it is " + kind_of(st.st_mode);
    struct stat marker {};
    if (lstat((path + "/" + kOutputMarker).c_str(), &marker) == 0 && S_ISREG(marker.st_mode)) return "";
    DIR *dir = opendir(path.c_str());
    if (!dir) return "cannot read folder " + path + ": " + errno_text(errno);
    bool empty = true;
    while (const dirent *entry = readdir(dir)) {
        if (std::strcmp(entry->d_name, ".") != 0 && std::strcmp(entry->d_name, "..") != 0) {
            empty = false;
            break;
        }
    }
    closedir(dir);
    if (empty) return "";
    return "refusing to replace folder " + path + ": it is not empty and holds no " + kOutputMarker +
           " marker, so it was not written by an urbantrench tool";
}

bool register_temp(const std::string &path) { return register_as(path, kFile); }
bool register_temp_dir(const std::string &path) { return register_as(path, kDir); }

void unregister_temp(const std::string &path) {
    std::lock_guard<std::mutex> lock(g_registry_mutex);
    for (auto &slot : g_slots) {
        const int kind = slot.state.load();
        if ((kind == kFile || kind == kDir) && path == slot.path) {
            slot.state.store(kFree);
            return;
        }
    }
}

void remove_registered_temps() {
    std::lock_guard<std::mutex> lock(g_registry_mutex);
    remove_all_slots();
    for (auto &slot : g_slots) slot.state.store(kFree);
}

void install_signal_cleanup() {
    struct sigaction action {};
    action.sa_handler = ut_io_cleanup_handler;
    sigemptyset(&action.sa_mask);
    // While one signal cleans up, the other must not interrupt it.
    sigaddset(&action.sa_mask, SIGINT);
    sigaddset(&action.sa_mask, SIGTERM);
    action.sa_flags = 0;
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

bool remove_tree(const std::string &path) { return remove_tree_c(path.c_str()); }

// ---- AtomicFile ----

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
    if (!active_) return;
    if (out_.is_open()) out_.close();
    unlink_with_companions(tmp_.c_str());
    unregister_temp(tmp_);
    active_ = false;
    written_ = false;
}

std::string AtomicFile::open(const std::string &path, const std::string &temp_suffix, bool open_stream) {
    discard();
    std::string target;
    if (auto err = check_output_path(path, &target); !err.empty()) return err;
    target_ = target;
    tmp_ = temp_sibling(target_, temp_suffix);
    mode_t mode = 0666;
    struct stat st {};
    const bool existed = stat(target_.c_str(), &st) == 0;
    // A stale temp of a dead process with our pid is ours to replace.
    (void)unlink(tmp_.c_str());
    // Registered before it exists: a signal between the two must still find it.
    if (!register_temp(tmp_))
        return "cannot register temporary file " + tmp_ + " for cleanup (too many open outputs)";
    const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
    if (fd < 0) {
        const std::string err = "cannot create " + tmp_ + ": " + errno_text(errno);
        unregister_temp(tmp_);
        return err;
    }
    if (existed) (void)fchmod(fd, st.st_mode & 07777);
    close(fd);
    active_ = true;
    if (open_stream) {
        out_.open(tmp_, std::ios::out | std::ios::trunc | std::ios::binary);
        if (!out_) {
            discard();
            return "cannot open " + tmp_ + " for writing";
        }
    }
    return "";
}

std::string sync_file(const std::string &path) {
    const int err = fsync_path(path, O_RDONLY);
    return err == 0 ? std::string() : "cannot write " + path + ": " + errno_text(err) + " (disk full?)";
}

std::string AtomicFile::finish_writing() {
    if (!active_) return "nothing to finish for " + target_;
    if (written_) return "";
    if (out_.is_open()) {
        out_.flush();
        const bool good = static_cast<bool>(out_);
        out_.close();
        if (!good || out_.fail()) {
            discard();
            return "write error on " + tmp_ + " (disk full?)";
        }
    }
    if (const std::string err = sync_file(tmp_); !err.empty()) {
        discard();
        return err;
    }
    written_ = true;
    return "";
}

std::string AtomicFile::commit() {
    if (!active_) return "nothing to commit for " + target_;
    if (const std::string err = finish_writing(); !err.empty()) return err;
    if (std::rename(tmp_.c_str(), target_.c_str()) != 0) {
        const std::string err = "cannot rename " + tmp_ + " onto " + target_ + ": " + errno_text(errno);
        discard();
        return err;
    }
    unregister_temp(tmp_);
    active_ = false;
    written_ = false;
    (void)fsync_path(dir_of(target_), O_RDONLY | O_DIRECTORY);
    return "";
}

// ---- AtomicDir ----

namespace {

void fsync_files_under(const std::string &dir, int depth) {
    if (depth > 32) return;
    DIR *d = opendir(dir.c_str());
    if (!d) return;
    while (const dirent *entry = readdir(d)) {
        if (std::strcmp(entry->d_name, ".") == 0 || std::strcmp(entry->d_name, "..") == 0) continue;
        const std::string p = dir + "/" + entry->d_name;
        struct stat st {};
        if (lstat(p.c_str(), &st) != 0) continue;
        if (S_ISREG(st.st_mode)) fsync_path(p, O_RDONLY);
        else if (S_ISDIR(st.st_mode)) fsync_files_under(p, depth + 1);
    }
    closedir(d);
    fsync_path(dir, O_RDONLY | O_DIRECTORY);
}

// Atomic swap of two paths; false with errno EINVAL/ENOSYS where unsupported.
bool exchange_paths(const std::string &a, const std::string &b) {
#if defined(SYS_renameat2)
    constexpr unsigned kRenameExchange = 2;  // RENAME_EXCHANGE of <linux/fs.h>
    return syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), kRenameExchange) == 0;
#else
    (void)a;
    (void)b;
    errno = ENOSYS;
    return false;
#endif
}

}  // namespace

AtomicDir::~AtomicDir() { discard(); }

void AtomicDir::discard() {
    if (!active_) return;
    (void)remove_tree(tmp_);
    unregister_temp(tmp_);
    active_ = false;
}

std::string AtomicDir::open(const std::string &path) {
    discard();
    target_ = strip_trailing_slashes(path);
    if (auto err = check_output_dir(target_); !err.empty()) return err;
    tmp_ = temp_sibling(target_, "");
    if (!remove_tree(tmp_)) return "cannot remove stale temporary folder " + tmp_;
    // Registered before it exists: a signal between the two must still find it.
    if (!register_temp_dir(tmp_))
        return "cannot register temporary folder " + tmp_ + " for cleanup (too many open outputs)";
    if (mkdir(tmp_.c_str(), 0777) != 0) {
        const std::string err = "cannot create folder " + tmp_ + ": " + errno_text(errno);
        unregister_temp(tmp_);
        return err;
    }
    active_ = true;
    std::ofstream marker(path_for(kOutputMarker), std::ios::out | std::ios::trunc);
    marker << "Written by an urbantrench tool as one unit; a later run may replace this folder.\n";
    marker.close();
    if (!marker) {
        discard();
        return "cannot write " + path_for(kOutputMarker);
    }
    return "";
}

std::string AtomicDir::commit() {
    if (!active_) return "nothing to commit for " + target_;
    fsync_files_under(tmp_, 0);
    for (int attempt = 0; attempt < 8; ++attempt) {
        if (auto err = check_output_dir(target_); !err.empty()) {
            discard();
            return err;
        }
        struct stat st {};
        if (lstat(target_.c_str(), &st) != 0) {
            if (std::rename(tmp_.c_str(), target_.c_str()) == 0) break;
            if (errno == EEXIST || errno == ENOTEMPTY) continue;  // another run was first
            const std::string err = "cannot rename " + tmp_ + " to " + target_ + ": " + errno_text(errno);
            discard();
            return err;
        }
        if (exchange_paths(tmp_, target_)) {
            // tmp_ now holds the earlier folder; it is still registered, so removed below.
            (void)remove_tree(tmp_);
            unregister_temp(tmp_);
            active_ = false;
            fsync_path(dir_of(target_), O_RDONLY | O_DIRECTORY);
            return "";
        }
        if (errno == ENOENT) continue;  // the earlier folder went away meanwhile
        if (errno != EINVAL && errno != ENOSYS) {
            const std::string err = "cannot exchange " + tmp_ + " with " + target_ + ": " + errno_text(errno);
            discard();
            return err;
        }
        // No atomic exchange on this file system: move the old folder aside first.
        const std::string old = temp_sibling(target_, ".old");
        (void)remove_tree(old);
        if (std::rename(target_.c_str(), old.c_str()) != 0 && errno != ENOENT) {
            const std::string err = "cannot move " + target_ + " aside: " + errno_text(errno);
            discard();
            return err;
        }
        const bool placed = std::rename(tmp_.c_str(), target_.c_str()) == 0;
        (void)remove_tree(old);
        if (placed) break;
    }
    struct stat st {};
    if (lstat(tmp_.c_str(), &st) == 0) {
        discard();
        return "cannot put " + target_ + " in place: other runs kept replacing it";
    }
    unregister_temp(tmp_);
    active_ = false;
    fsync_path(dir_of(target_), O_RDONLY | O_DIRECTORY);
    return "";
}

}  // namespace ut::io
