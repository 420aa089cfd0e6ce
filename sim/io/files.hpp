#pragma once
// Output files that appear whole or not at all. A run's time history, the summary CSV and the
// manifest are written to a temporary file beside the final path and renamed onto it only after
// every byte reached the disk, so a crash, a full disk or a killed batch job never leaves a
// truncated CSV that a later merge step would take for a finished run. rename(2) within one
// directory is atomic on POSIX file systems; that is why the temporary lives in the same directory.
#include <cstddef>
#include <stdexcept>
#include <cstdint>
#include <string>
#include <vector>
#include <string_view>

#include "sim/io/sha256.hpp"

namespace wtsim::io {

/// The system's text for errno value `err` (strerror's, without its shared static buffer:
/// batch runs write from many threads).
std::string error_text(int err);

/// A file written through a temporary `<dir>/.<name>.tmp.<pid>.<counter>` and renamed onto
/// `<dir>/<name>` by commit(). Writes are buffered (kBufferBytes) and hashed (SHA-256) as they
/// arrive. Destroyed without a successful commit(), it removes the temporary and leaves any existing
/// final file untouched. Every I/O failure throws std::runtime_error naming the final path and the
/// system's error text (strerror(errno)); after one, the object only accepts destruction.
/// Not thread-safe: one writer per file.
class AtomicFile {
 public:
  /// [B] write buffer: below malloc's mmap threshold (128 KiB), so each new file reuses heap
  /// memory instead of faulting in fresh pages (a 1 MiB buffer cost 0.5 ms a run in page faults).
  static constexpr std::size_t kBufferBytes = std::size_t{64} << 10;

  /// Creates the temporary file (mode 0666 & ~umask). Throws std::runtime_error when it cannot,
  /// e.g. because the directory does not exist.
  /// What commit() guarantees. `atomic`: the final name shows either nothing or the whole file,
  /// through a crash or kill of this process (rename(2)). `durable`: also through a power loss
  /// (fsync of the data and the directory), at the cost of a disk flush per file.
  enum class Durability { atomic, durable };
  explicit AtomicFile(std::string final_path, Durability durability = Durability::durable);
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  /// Appends bytes (buffered; a write larger than the buffer goes straight to the file).
  void write(std::string_view data);
  /// Flushes, fsyncs, closes and renames the temporary onto path(); returns the SHA-256 (hex) of
  /// all bytes written. The containing directory is then fsynced too, best effort (some file
  /// systems refuse fsync on directories; the rename is atomic either way).
  std::string commit();

  const std::string& path() const { return final_path_; }      ///< the final path
  const std::string& temp_path() const { return temp_path_; }  ///< the temporary, until commit
  std::uint64_t bytes_written() const { return bytes_; }
  bool committed() const { return committed_; }

 private:
  void flush_buffer();
  void write_all(const char* data, std::size_t size);
  [[noreturn]] void fail(const char* what);  // throws with final path and strerror(errno)
  void check_usable() const;

  std::string final_path_;
  std::string temp_path_;
  std::string dir_;         // directory of final_path_ ("." when it has none)
  int fd_ = -1;
  std::string buffer_;
  Sha256 hash_;
  std::uint64_t bytes_ = 0;
  bool committed_ = false;
  bool failed_ = false;
  std::string failure_;  ///< the first failure's message, repeated by every later call
  Durability durability_ = Durability::durable;
};

/// Writes `contents` to `path` atomically (AtomicFile) and returns its SHA-256 in hex.
std::string write_file_atomic(const std::string& path, std::string_view contents);

/// mkdir -p: creates `path` and any missing parents (mode 0777 & ~umask). Succeeds when it already
/// is a directory; throws std::runtime_error naming the path (and the failing component) otherwise.
void ensure_directory(const std::string& path);

}  // namespace wtsim::io

namespace wtsim::io {

/// A command's output directory that it may not write: an empty or unusable --out, or a directory
/// another process is writing (a user error: the CLI exits 2 before anything is written).
class OutputDirError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Refuses, as OutputDirError naming `option` and the path, an output directory that is empty
/// (which "DIR/runs" would turn into "/runs") or names an existing file that is not a directory.
/// A path that does not exist yet is fine: the writer creates it.
void check_output_dir(const std::string& dir, const std::string& option = "--out");

/// The path made absolute and normal, through the symbolic links of the part that exists: what
/// two spellings of one directory have in common.
std::string resolved_path(const std::string& path);

/// Refuses, as OutputDirError, an output directory that is one of `inputs`, lies inside one or
/// contains one: writing it would change what is being read. `plural` and `singular` name the
/// inputs in the message ("shards", "shard"): "--out: expected a directory apart from the
/// <plural>, found 'OUT', which lies inside the input <singular> 'IN'".
void check_output_apart(const std::vector<std::string>& inputs, const std::string& out, const std::string& plural,
                        const std::string& singular);

/// An advisory lock on an output directory, held from construction to destruction: flock(2) on
/// DIR/.wtsim.lock (created O_CLOEXEC, so no child inherits it), the holder's pid and command
/// written into it, so that a second writer is told who holds the directory. The constructor
/// checks the path (check_output_dir), creates DIR (mkdir -p) and takes the lock without waiting
/// (the file then reads "pid N (its command line)", `command` where /proc gives none);
/// another holder is an OutputDirError naming its pid and command. The kernel drops the lock when
/// the holder dies, even by SIGKILL (the file then stays, unlocked, and the next writer takes it).
/// Destruction removes the file while still holding the lock, and DIR itself when the lock created
/// it and nothing else was written there. The file is hidden and in no manifest.
class DirectoryLock {
 public:
  static constexpr const char* kFileName = ".wtsim.lock";
  DirectoryLock(const std::string& dir, const std::string& command, const std::string& option = "--out");
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_, path_;
  int fd_ = -1;
  bool created_dir_ = false;
};

}  // namespace wtsim::io
