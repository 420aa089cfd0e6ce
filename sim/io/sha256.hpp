#pragma once
// SHA-256 (FIPS 180-4, sec. 6.2), written from the standard. Used for the config digest in each
// output manifest and the digest of every file the simulator writes, so two runs can be compared
// byte for byte without keeping both.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace wtsim::io {

/// Incremental SHA-256: feed any number of update() calls; hex_digest() may be called at any time
/// (it pads a copy of the state), and more data may follow.
class Sha256 {
 public:
  Sha256() { reset(); }
  void reset();
  void update(std::string_view data);
  /// 64 lower-case hex characters of the digest of everything passed to update() so far.
  std::string hex_digest() const;
  /// The 32 digest bytes, big-endian word order as in FIPS 180-4 sec. 6.2.2 step 4.
  std::array<std::uint8_t, 32> digest() const;

 private:
  void compress(const std::uint8_t* block);  // one 512-bit block, sec. 6.2.2 steps 1-4
  void compress_portable(const std::uint8_t* block);  // the same in plain C++ (no SHA extensions)
 public:
  /// Whether compress() uses the processor's SHA extensions (x86 SHA-NI), for the benchmarks.
  static bool hardware_accelerated();
 private:

  std::array<std::uint32_t, 8> h_;     // H^(i), sec. 5.3.3 initial value
  std::array<std::uint8_t, 64> buf_;   // partial block
  std::size_t buf_len_ = 0;            // bytes held in buf_
  std::uint64_t total_bytes_ = 0;      // message length so far (the padding needs it in bits)
};

/// SHA-256 of `data` as 64 lower-case hex characters.
std::string sha256_hex(std::string_view data);

}  // namespace wtsim::io
