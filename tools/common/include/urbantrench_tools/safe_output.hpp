// Safe outputs for the command-line tools: a path is replaced only when it is a regular
// file or a new name, a file or a whole folder appears complete or not at all, and a
// SIGINT/SIGTERM leaves no temporary file behind.
//
// C++17 and POSIX only (plus Linux's renameat2 when present): no GDAL, no SDK.
//
//   ut::io::install_signal_cleanup();          // once, at the start of main()
//   ut::io::AtomicFile out;
//   if (auto err = out.open("result.csv"); !err.empty()) { std::cerr << err; return 1; }
//   out.stream() << "a,b\n";
//   if (auto err = out.commit(); !err.empty()) { std::cerr << err; return 1; }
#pragma once

#include <fstream>
#include <string>

namespace ut::io {

// "" when `path` may be replaced by a regular file, else a message naming the path and
// why not. Replaceable: a new name in an existing folder; a regular file; a symlink whose
// final target (after every link) is a regular file or a new name in an existing folder.
// *target (may be NULL) receives what gets replaced: `path` itself, or for a symlink its
// resolved final target, so the link stays a link. Refused: directories, character and
// block devices (/dev/null), FIFOs, sockets, a link loop, a path in a missing folder.
std::string check_output_path(const std::string &path, std::string *target);

// "" when `path` may be replaced by a folder written by AtomicDir: a new name in an
// existing folder, an empty folder, or a folder holding the marker file kOutputMarker
// (one written by an earlier run). Anything else, symlinks included, is refused.
std::string check_output_dir(const std::string &path);

// Name of the marker file AtomicDir writes into every folder it makes.
extern const char *const kOutputMarker;

// Registry of temporary files and folders removed by the handlers of
// install_signal_cleanup(). A fixed table of kMaxTemps paths of up to kMaxTempPathChars
// bytes: the handler reads it without allocating. For a file, path+"-journal", "-wal"
// and "-shm" (SQLite's companions) are removed too; a folder is removed with what it
// holds. false when the table is full or the path too long (then it is not registered).
constexpr int kMaxTemps = 64;
constexpr int kMaxTempPathChars = 4096;
bool register_temp(const std::string &path);
bool register_temp_dir(const std::string &path);
void unregister_temp(const std::string &path);  // file or folder
// Removes every registered temp now (what the handler does), and empties the table.
void remove_registered_temps();

// SIGINT -> remove the registered temps, _exit(130); SIGTERM -> the same, _exit(143).
// Idempotent.
void install_signal_cleanup();

// Removes a folder and everything under it (no symlink is followed); true when it is gone.
bool remove_tree(const std::string &path);

// A file written under a temporary name in the target's folder (".NAME.tmpPID" plus
// `temp_suffix`, e.g. ".gpkg" for writers that choose a format by extension), registered
// for signal cleanup, then fsynced and renamed onto the target by commit(). For a symlink
// the target is its resolved final target (see check_output_path). An existing target's
// permission bits are kept. Destroyed without commit(), the temp is removed.
class AtomicFile {
  public:
    AtomicFile() = default;
    ~AtomicFile();
    AtomicFile(const AtomicFile &) = delete;
    AtomicFile &operator=(const AtomicFile &) = delete;

    // "" or a message. With open_stream false only the temp name is reserved (an empty
    // file created exclusively) for a writer that opens the path itself.
    std::string open(const std::string &path, const std::string &temp_suffix = "", bool open_stream = true);
    std::ofstream &stream() { return out_; }
    const std::string &temp_path() const { return tmp_; }
    const std::string &target_path() const { return target_; }
    // Flushes and closes the stream and fsyncs the temp: the file is complete on disk
    // under its temporary name, for a writer that puts several outputs in place together
    // (commit() each once all are written). "" or a message (then the temp is removed and
    // the target untouched). Idempotent.
    std::string finish_writing();
    // finish_writing() if not yet done, renames onto the target and fsyncs the folder. ""
    // or a message (then the temp is removed and the target untouched).
    std::string commit();
    // Removes the temp without touching the target.
    void discard();

  private:
    std::string target_, tmp_;
    std::ofstream out_;
    bool active_ = false;
    bool written_ = false;  // finish_writing() done
};

// "" once the file at `path` is on disk (fsync), else a message naming it and the error.
std::string sync_file(const std::string &path);

// A folder written as one unit: everything goes into a sibling temp folder
// (".NAME.tmpPID", registered for signal cleanup, holding the marker file), and commit()
// puts it in place. An earlier folder is replaced only if check_output_dir() accepts it,
// by an atomic exchange (Linux renameat2 RENAME_EXCHANGE) then removal of the old one;
// two concurrent runs into the same path therefore leave the complete folder of one of
// them, never a mix. Where the exchange is not supported the old folder is moved aside
// first (a short window with no folder at the path).
class AtomicDir {
  public:
    AtomicDir() = default;
    ~AtomicDir();
    AtomicDir(const AtomicDir &) = delete;
    AtomicDir &operator=(const AtomicDir &) = delete;

    std::string open(const std::string &path);
    const std::string &temp_path() const { return tmp_; }
    const std::string &target_path() const { return target_; }
    // Where to write `name` now: temp_path() + "/" + name.
    std::string path_for(const std::string &name) const { return tmp_ + "/" + name; }
    // fsyncs the files, puts the folder in place. "" or a message (temp removed, any
    // earlier folder untouched).
    std::string commit();
    void discard();

  private:
    std::string target_, tmp_;
    bool active_ = false;
};

}  // namespace ut::io
