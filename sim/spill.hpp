#pragma once
// An append-only sequence of plain records that keeps at most one block in memory and spills the
// rest to an unlinked temporary file, so that a run's memory does not grow with its duration
// (issue 8). Read back forward or backward, a chunk of a block at a time.
#include <cstddef>
#include <memory>
#include <type_traits>
#include <vector>

namespace wtsim::sim {

namespace detail {
/// A descriptor of an unlinked temporary file in $TMPDIR (or /tmp): gone when closed, whatever
/// happens. Appends with write(2), reads with pread(2), so readers on several threads need no lock.
class SpillFile {
 public:
  SpillFile();
  ~SpillFile();
  SpillFile(const SpillFile&) = delete;
  SpillFile& operator=(const SpillFile&) = delete;
  void append(const void* data, std::size_t bytes);
  void read(std::size_t offset, void* data, std::size_t bytes) const;

 private:
  int fd_ = -1;
};
}  // namespace detail

template <class T>
class Spill {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  /// Records held in memory before a block goes to disk (a 10 s record at 200 Hz fits).
  static constexpr std::size_t kBlock = 4096;
  /// Records a reader takes from disk at a time: an eighth of a block, so the readers the metrics
  /// walk a spilled trace with (two at once) add little to the block held for writing.
  static constexpr std::size_t kChunk = kBlock / 8;
  static_assert(kBlock % kChunk == 0, "spilled blocks are whole chunks");

  void push(const T& v) {
    if (block_.size() == kBlock) {
      if (!file_) file_ = std::make_unique<detail::SpillFile>();
      file_->append(block_.data(), sizeof(T) * block_.size());
      spilled_ += block_.size();
      block_.clear();
    }
    block_.push_back(v);
  }
  std::size_t size() const { return spilled_ + block_.size(); }
  bool empty() const { return size() == 0; }

  /// Calls f(const T&) on every record in order.
  template <class F>
  void for_each(F&& f) const {
    std::vector<T> buf;
    for (std::size_t b = 0; b < spilled_; b += kChunk) {
      read_chunk(b, buf);
      for (const T& v : buf) f(v);
    }
    for (const T& v : block_) f(v);
  }
  /// Calls f(const T&) on every record from the last to the first.
  template <class F>
  void for_each_reverse(F&& f) const {
    for (auto it = block_.rbegin(); it != block_.rend(); ++it) f(*it);
    std::vector<T> buf;
    for (std::size_t b = spilled_; b > 0;) {
      b -= kChunk;
      read_chunk(b, buf);
      for (auto it = buf.rbegin(); it != buf.rend(); ++it) f(*it);
    }
  }

  /// Forward reader for walking two sequences in step.
  class Reader {
   public:
    explicit Reader(const Spill& s) : s_(s) {}
    bool next(T& out) {
      if (i_ >= s_.size()) return false;
      if (i_ < s_.spilled_) {
        if (i_ % kChunk == 0) s_.read_chunk(i_, buf_);
        out = buf_[i_ % kChunk];
      } else {
        out = s_.block_[i_ - s_.spilled_];
      }
      ++i_;
      return true;
    }

   private:
    const Spill& s_;
    std::vector<T> buf_;
    std::size_t i_ = 0;
  };

 private:
  void read_chunk(std::size_t first, std::vector<T>& buf) const {
    buf.resize(kChunk);  // spilled blocks are always full, so are their chunks
    file_->read(first * sizeof(T), buf.data(), sizeof(T) * kChunk);
  }
  std::vector<T> block_;
  std::unique_ptr<detail::SpillFile> file_;
  std::size_t spilled_ = 0;
};

}  // namespace wtsim::sim
