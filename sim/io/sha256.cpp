#include "sim/io/sha256.hpp"

namespace wtsim::io {

void Sha256::reset() { sha256_init(&ctx_); }

void Sha256::update(std::string_view data) {
  sha256_update(&ctx_, data.size(), reinterpret_cast<const std::uint8_t*>(data.data()));
}

std::array<std::uint8_t, 32> Sha256::digest() const {
  // sha256_digest() pads and then resets the context it is given: a copy keeps this one going.
  sha256_ctx copy = ctx_;
  std::array<std::uint8_t, 32> out{};
  sha256_digest(&copy, SHA256_DIGEST_SIZE, out.data());
  return out;
}

std::string Sha256::hex_digest() const {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  s.reserve(64);
  for (std::uint8_t b : digest()) {
    s.push_back(kHex[b >> 4]);
    s.push_back(kHex[b & 15]);
  }
  return s;
}

std::string sha256_hex(std::string_view data) {
  Sha256 h;
  h.update(data);
  return h.hex_digest();
}

}  // namespace wtsim::io
