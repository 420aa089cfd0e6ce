#include "sim/io/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <cerrno>
#include <stdexcept>
#include <system_error>
#include <utility>

namespace wtsim::io {

namespace {

std::atomic<std::uint64_t> g_temp_counter{0};

}  // namespace

std::string error_text(int err) { return std::error_code(err, std::generic_category()).message(); }

AtomicFile::AtomicFile(std::string final_path, Durability durability)
    : final_path_(std::move(final_path)), durability_(durability) {
  const std::size_t slash = final_path_.rfind('/');
  const std::string name = slash == std::string::npos ? final_path_ : final_path_.substr(slash + 1);
  if (name.empty() || name == "." || name == "..") {
    throw std::runtime_error("cannot write '" + final_path_ + "': the path names a directory, not a file");
  }
  // Same directory as the final path, so that the rename cannot cross file systems.
  const std::string dir_prefix = slash == std::string::npos ? "" : final_path_.substr(0, slash + 1);
  dir_ = dir_prefix.empty() ? "." : dir_prefix;
  temp_path_ = dir_prefix + "." + name + ".tmp." + std::to_string(::getpid()) + "." +
               std::to_string(g_temp_counter.fetch_add(1));
  do {
    fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) {
    const int err = errno;
    temp_path_.clear();  // nothing to remove
    throw std::runtime_error("cannot create '" + final_path_ + "' (temporary file in " + dir_ +
                             "): " + error_text(err));
  }
  buffer_.reserve(kBufferBytes);
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : final_path_(std::move(other.final_path_)),
      temp_path_(std::move(other.temp_path_)),
      dir_(std::move(other.dir_)),
      fd_(std::exchange(other.fd_, -1)),
      buffer_(std::move(other.buffer_)),
      hash_(other.hash_),
      bytes_(other.bytes_),
      committed_(other.committed_),
      failed_(other.failed_),
      failure_(std::move(other.failure_)),
      durability_(other.durability_) {
  other.temp_path_.clear();
  other.failed_ = true;  // the husk accepts nothing
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_path_.empty()) ::unlink(temp_path_.c_str());
}

void AtomicFile::fail(const char* what) {
  const int err = errno;
  failed_ = true;
  failure_ = std::string("cannot ") + what + " '" + final_path_ + "' (temporary '" + temp_path_ + "'): " +
             error_text(err);
  throw std::runtime_error(failure_);
}

void AtomicFile::check_usable() const {
  if (committed_) throw std::logic_error("AtomicFile '" + final_path_ + "' used after commit()");
  if (failed_) {
    // The first failure says why (e.g. "No space left on device"): a later call must not hide it.
    throw std::runtime_error(failure_.empty() ? "cannot write '" + final_path_ + "': an earlier write or commit failed"
                                              : failure_);
  }
}

void AtomicFile::write_all(const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write");
    }
    if (n == 0) {  // no progress and no error code: report it as the device being full
      errno = ENOSPC;
      fail("write");
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::flush_buffer() {
  if (buffer_.empty()) return;
  write_all(buffer_.data(), buffer_.size());
  buffer_.clear();  // keeps its capacity
}

void AtomicFile::write(std::string_view data) {
  check_usable();
  hash_.update(data);
  bytes_ += data.size();
  if (buffer_.size() + data.size() <= kBufferBytes) {
    buffer_.append(data.data(), data.size());
    return;
  }
  flush_buffer();
  if (data.size() >= kBufferBytes) {
    write_all(data.data(), data.size());
  } else {
    buffer_.append(data.data(), data.size());
  }
}

std::string AtomicFile::commit() {
  check_usable();
  flush_buffer();
  // The data must be on disk before the rename makes it visible under the final name; otherwise a
  // crash could leave a complete-looking name over empty blocks.
  while (durability_ == Durability::durable && ::fsync(fd_) != 0) {
    if (errno != EINTR) fail("fsync");
  }
  const int fd = std::exchange(fd_, -1);  // close is never retried (the descriptor is gone on Linux)
  if (::close(fd) != 0) fail("close");
  if (::rename(temp_path_.c_str(), final_path_.c_str()) != 0) fail("rename temporary file onto");
  committed_ = true;
  temp_path_.clear();

  // Make the new directory entry durable too; best effort, the rename is already atomic.
  if (durability_ == Durability::atomic) return hash_.hex_digest();
  int dfd;
  do {
    dfd = ::open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  } while (dfd < 0 && errno == EINTR);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
  return hash_.hex_digest();
}

std::string write_file_atomic(const std::string& path, std::string_view contents) {
  AtomicFile f(path);
  f.write(contents);
  return f.commit();
}

namespace {

// Creates one directory; success when it exists already as a directory.
void make_one(const std::string& dir, const std::string& requested) {
  if (::mkdir(dir.c_str(), 0777) == 0) return;
  const int err = errno;
  struct stat st {};
  if (err == EEXIST && ::stat(dir.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return;  // also covers a concurrent mkdir of the same path
    throw std::runtime_error("cannot create directory '" + requested + "': '" + dir +
                             "' exists and is not a directory");
  }
  std::string msg = "cannot create directory '" + requested + "'";
  if (dir != requested) msg += " (at '" + dir + "')";
  throw std::runtime_error(msg + ": " + error_text(err));
}

}  // namespace

void ensure_directory(const std::string& path) {
  if (path.empty()) throw std::runtime_error("cannot create directory '': empty path");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return;
  // Each prefix ending before a '/', then the whole path; "/" and repeated slashes are skipped.
  for (std::size_t pos = path.find('/', 1); pos != std::string::npos; pos = path.find('/', pos + 1)) {
    if (path[pos - 1] == '/') continue;
    make_one(path.substr(0, pos), path);
  }
  if (path.back() != '/') make_one(path, path);
}

void check_output_dir(const std::string& dir, const std::string& option) {
  if (dir.empty())
    throw OutputDirError(option + ": expected a directory path, found an empty string");
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    throw OutputDirError(option + ": expected a directory, found '" + dir + "', an existing file that is not a directory");
}

namespace {

/// What a holder wrote into its lock file ("pid N (wtsim run ...)"), printable bytes only.
std::string holder_of(int fd) {
  char buf[256];
  ssize_t n;
  do {
    n = ::pread(fd, buf, sizeof buf - 1, 0);
  } while (n < 0 && errno == EINTR);
  std::string text;
  for (ssize_t i = 0; i < n; ++i)
    if (buf[i] >= 0x20 && buf[i] < 0x7f) text += buf[i];
  return text.empty() ? "a process that has not yet said which" : text;
}

/// This process's command line from /proc/self/cmdline (words joined by spaces, at most 200
/// bytes), or `fallback` where there is none.
std::string own_command_line(const std::string& fallback) {
  std::string text;
  const int fd = ::open("/proc/self/cmdline", O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    char buf[512];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    ::close(fd);
    for (ssize_t i = 0; i < n; ++i) text += buf[i] == '\0' ? ' ' : buf[i];
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  if (text.empty()) return fallback;
  return text.size() > 200 ? text.substr(0, 200) + "..." : text;
}

}  // namespace

DirectoryLock::DirectoryLock(const std::string& dir, const std::string& command, const std::string& option)
    : dir_(dir), path_(dir + "/" + kFileName) {
  check_output_dir(dir, option);
  struct stat st {};
  created_dir_ = ::stat(dir.c_str(), &st) != 0;
  ensure_directory(dir);
  // The holder removes the file when it is done; a process that opened it just before must then
  // not believe it holds the lock: after flock, the open file must still be the one at the path.
  for (int attempt = 0; attempt < 100; ++attempt) {
    int fd;
    do {
      fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
    } while (fd < 0 && errno == EINTR);
    if (fd < 0) {
      const int err = errno;
      throw std::runtime_error("cannot create the lock file '" + path_ + "': " + error_text(err));
    }
    int rc;
    do {
      rc = ::flock(fd, LOCK_EX | LOCK_NB);
    } while (rc != 0 && errno == EINTR);
    if (rc != 0) {
      const int err = errno;
      const std::string holder = err == EWOULDBLOCK ? holder_of(fd) : "";
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw OutputDirError(option + ": expected a directory no other process writes, found '" + dir +
                             "' locked by " + holder + " (" + path_ + "); wait for it to finish or choose another");
      throw std::runtime_error("cannot lock '" + path_ + "': " + error_text(err));
    }
    struct stat by_fd {}, by_path {};
    if (::fstat(fd, &by_fd) == 0 && ::stat(path_.c_str(), &by_path) == 0 && by_fd.st_dev == by_path.st_dev &&
        by_fd.st_ino == by_path.st_ino) {
      fd_ = fd;
      break;
    }
    ::close(fd);  // removed by its holder between our open and flock: take the new one
  }
  if (fd_ < 0) throw std::runtime_error("cannot lock '" + path_ + "': it keeps being replaced");
  const std::string text = "pid " + std::to_string(::getpid()) + " (" + own_command_line(command) + ")\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    // The lock holds without the text; a second writer is then told less. Not worth failing for.
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still locked: see the constructor
  ::close(fd_);
  if (created_dir_) ::rmdir(dir_.c_str());  // only succeeds when nothing was written
}

std::string resolved_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path r = fs::weakly_canonical(fs::absolute(path), ec);
  return (ec ? fs::absolute(path).lexically_normal() : r).string();
}

namespace {
/// `inner` is `outer` or lies inside it (both resolved).
bool within(const std::filesystem::path& inner, const std::filesystem::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}
}  // namespace

void check_output_apart(const std::vector<std::string>& inputs, const std::string& out, const std::string& plural,
                        const std::string& singular) {
  const std::filesystem::path o = resolved_path(out);
  for (const std::string& d : inputs) {
    const std::filesystem::path s = resolved_path(d);
    const char* how = s == o ? "is" : within(o, s) ? "lies inside" : within(s, o) ? "contains" : nullptr;
    if (how)
      throw OutputDirError("--out: expected a directory apart from the " + plural + ", found '" + out + "', which " +
                           how + " the input " + singular + " '" + d + "'");
  }
}

}  // namespace wtsim::io
