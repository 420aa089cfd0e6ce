// Atomic output files: the final name shows either nothing (or the previous file) or the complete
// new contents, never a partial file, and no temporary is left behind.
#include "sim/io/files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace wtsim::io {
namespace {

namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> entries(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

class FilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/wtsim_files_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

TEST_F(FilesTest, CommitWritesExactContentsAndReturnsTheirHash) {
  const std::string path = dir_ + "/out.csv";
  AtomicFile f(path);
  EXPECT_EQ(f.path(), path);
  f.write("a");
  f.write("");
  f.write("bc");
  EXPECT_FALSE(fs::exists(path)) << "final name visible before commit";
  const std::string hash = f.commit();
  EXPECT_EQ(read_all(path), "abc");
  // FIPS 180-4 "abc" vector: the hash is of exactly the bytes written.
  EXPECT_EQ(hash, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"out.csv"});
}

TEST_F(FilesTest, StreamsMoreThanTheBuffer) {
  // 3.5 MiB in pieces of 1 B .. 1.5 MiB: buffered appends, flushes, and a direct write of a piece
  // larger than the 1 MiB buffer must all land in order.
  const std::string path = dir_ + "/big.csv";
  std::string expected;
  AtomicFile f(path);
  std::size_t sizes[] = {1, 1000, AtomicFile::kBufferBytes - 5, 17, 3 * AtomicFile::kBufferBytes / 2,
                         AtomicFile::kBufferBytes / 2, 4096, 1};
  char c = 'A';
  for (std::size_t n : sizes) {
    std::string piece(n, c);
    c = static_cast<char>(c == 'Z' ? 'A' : c + 1);
    expected += piece;
    f.write(piece);
  }
  EXPECT_EQ(f.bytes_written(), expected.size());
  const std::string hash = f.commit();
  EXPECT_EQ(read_all(path), expected);
  EXPECT_EQ(hash, sha256_hex(expected));
}

TEST_F(FilesTest, TemporaryLivesBesideTheFinalPath) {
  // <dir>/.<name>.tmp.<pid>.<counter>: same directory, so the rename stays on one file system.
  AtomicFile a(dir_ + "/run.csv");
  AtomicFile b(dir_ + "/run.csv");  // a second writer of the same name gets its own temporary
  const std::string prefix = dir_ + "/.run.csv.tmp." + std::to_string(::getpid()) + ".";
  EXPECT_EQ(a.temp_path().rfind(prefix, 0), 0u) << a.temp_path();
  EXPECT_EQ(b.temp_path().rfind(prefix, 0), 0u) << b.temp_path();
  EXPECT_NE(a.temp_path(), b.temp_path());
  EXPECT_TRUE(fs::exists(a.temp_path()));
  EXPECT_EQ(entries(dir_).size(), 2u);
}

TEST_F(FilesTest, RelativePathWithoutDirectory) {
  // A bare file name writes into the current directory, temporary included.
  const fs::path old = fs::current_path();
  fs::current_path(dir_);
  {
    AtomicFile f("plain.txt");
    EXPECT_EQ(f.temp_path().rfind(".plain.txt.tmp.", 0), 0u) << f.temp_path();
    f.write("x\n");
    f.commit();
  }
  fs::current_path(old);
  EXPECT_EQ(read_all(dir_ + "/plain.txt"), "x\n");
}

TEST_F(FilesTest, AbandonedFileLeavesNothingBehind) {
  {
    AtomicFile f(dir_ + "/never.csv");
    f.write(std::string(2 * AtomicFile::kBufferBytes, 'x'));  // some of it already on disk
  }
  EXPECT_TRUE(entries(dir_).empty());
}

TEST_F(FilesTest, AbandonedFileKeepsThePreviousVersion) {
  const std::string path = dir_ + "/summary.csv";
  write_file_atomic(path, "old\n");
  {
    AtomicFile f(path);
    f.write("new, but the run died\n");
  }
  EXPECT_EQ(read_all(path), "old\n");
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"summary.csv"});
}

TEST_F(FilesTest, CommitReplacesThePreviousVersion) {
  const std::string path = dir_ + "/summary.csv";
  write_file_atomic(path, "old contents, longer than the new\n");
  const std::string hash = write_file_atomic(path, "new\n");
  EXPECT_EQ(read_all(path), "new\n");
  EXPECT_EQ(hash, sha256_hex("new\n"));
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"summary.csv"});
}

TEST_F(FilesTest, EmptyFile) {
  const std::string path = dir_ + "/empty";
  EXPECT_EQ(write_file_atomic(path, ""), sha256_hex(""));
  EXPECT_TRUE(fs::exists(path));
  EXPECT_EQ(fs::file_size(path), 0u);
}

TEST_F(FilesTest, MissingDirectoryThrowsNamingThePath) {
  const std::string path = dir_ + "/no/such/dir/out.csv";
  try {
    AtomicFile f(path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::error_code(ENOENT, std::generic_category()).message()), std::string::npos)
        << msg;
  }
  EXPECT_THROW(write_file_atomic(path, "x"), std::runtime_error);
  EXPECT_TRUE(entries(dir_).empty());
}

TEST_F(FilesTest, DirectoryPathIsRejected) {
  EXPECT_THROW(AtomicFile(dir_ + "/"), std::runtime_error);
  EXPECT_THROW(AtomicFile(dir_ + "/.."), std::runtime_error);
}

TEST_F(FilesTest, UseAfterCommitIsAnError) {
  AtomicFile f(dir_ + "/once.csv");
  f.write("1\n");
  f.commit();
  EXPECT_TRUE(f.committed());
  EXPECT_THROW(f.write("2\n"), std::logic_error);
  EXPECT_THROW(f.commit(), std::logic_error);
  EXPECT_EQ(read_all(dir_ + "/once.csv"), "1\n");
}

TEST_F(FilesTest, MovedFileKeepsItsData) {
  AtomicFile a(dir_ + "/moved.csv");
  a.write("head\n");
  AtomicFile b(std::move(a));
  b.write("tail\n");
  EXPECT_THROW(a.write("x"), std::runtime_error);  // NOLINT(bugprone-use-after-move): intended
  EXPECT_EQ(b.commit(), sha256_hex("head\ntail\n"));
  EXPECT_EQ(read_all(dir_ + "/moved.csv"), "head\ntail\n");
}

TEST_F(FilesTest, EnsureDirectoryMakesParentsAndIsIdempotent) {
  const std::string deep = dir_ + "/runs//case 19-03/ideal/";
  ensure_directory(deep);
  EXPECT_TRUE(fs::is_directory(dir_ + "/runs/case 19-03/ideal"));
  EXPECT_NO_THROW(ensure_directory(deep));
  EXPECT_NO_THROW(ensure_directory(dir_));
  write_file_atomic(deep + "x.csv", "ok\n");
  EXPECT_EQ(read_all(dir_ + "/runs/case 19-03/ideal/x.csv"), "ok\n");
}

TEST_F(FilesTest, EnsureDirectoryThroughAFileThrowsNamingThePath) {
  write_file_atomic(dir_ + "/plain", "I am a file\n");
  for (const std::string& path : {dir_ + "/plain", dir_ + "/plain/sub/dir"}) {
    try {
      ensure_directory(path);
      FAIL() << "no exception for " << path;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ensure_directory(""), std::runtime_error);
}

}  // namespace
}  // namespace wtsim::io
