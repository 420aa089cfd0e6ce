#pragma once
// SHA-256 (FIPS 180-4) through libnettle (Debian nettle-dev), whose x86-64 build picks the
// processor's SHA extensions at load time when there are any. Used for the config digest in each
// output manifest and the digest of every file the simulator writes, so two runs can be compared
// byte for byte without keeping both.
#include <nettle/sha2.h>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace wtsim::io {

/// Incremental SHA-256: feed any number of update() calls; hex_digest() may be called at any time
/// (it finishes a copy of the state), and more data may follow.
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
  sha256_ctx ctx_;
};

/// SHA-256 of `data` as 64 lower-case hex characters.
std::string sha256_hex(std::string_view data);

}  // namespace wtsim::io
