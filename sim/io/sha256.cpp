#include "sim/io/sha256.hpp"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#include <immintrin.h>
#endif

namespace wtsim::io {

namespace {

// Sec. 4.2.2: the first 32 bits of the fractional parts of the cube roots of the first 64 primes.
constexpr std::uint32_t kK[64] = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2,
};

// Sec. 4.1.2 functions; ROTR^n is sec. 3.2.
constexpr std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
constexpr std::uint32_t ch(std::uint32_t x, std::uint32_t y, std::uint32_t z) { return (x & y) ^ (~x & z); }
constexpr std::uint32_t maj(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return (x & y) ^ (x & z) ^ (y & z);
}
constexpr std::uint32_t big_sigma0(std::uint32_t x) { return rotr(x, 2) ^ rotr(x, 13) ^ rotr(x, 22); }
constexpr std::uint32_t big_sigma1(std::uint32_t x) { return rotr(x, 6) ^ rotr(x, 11) ^ rotr(x, 25); }
constexpr std::uint32_t small_sigma0(std::uint32_t x) { return rotr(x, 7) ^ rotr(x, 18) ^ (x >> 3); }
constexpr std::uint32_t small_sigma1(std::uint32_t x) { return rotr(x, 17) ^ rotr(x, 19) ^ (x >> 10); }

#if defined(__x86_64__) && defined(__GNUC__)
// The same compression with the x86 SHA extensions (Intel, "New Instructions Supporting the
// Secure Hash Algorithm on Intel Architecture Processors", 2013): sha256rnds2 does two rounds on
// the state held as ABEF/CDGH, sha256msg1/msg2 extend the message schedule four words at a time.
// About 15x fewer instructions than the portable rounds; picked at run time by CPUID, so the
// program still runs (and gives the same digests) on processors without them.
__attribute__((target("sha,sse4.1,ssse3"))) void compress_shani(std::uint32_t* h, const std::uint8_t* block) {
  const __m128i bswap = _mm_set_epi64x(0x0c0d0e0f08090a0bULL, 0x0405060700010203ULL);
  __m128i tmp = _mm_loadu_si128(reinterpret_cast<const __m128i*>(h));          // D C B A
  __m128i st1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(h + 4));      // H G F E
  tmp = _mm_shuffle_epi32(tmp, 0xB1);                                          // C D A B
  st1 = _mm_shuffle_epi32(st1, 0x1B);                                          // E F G H
  __m128i st0 = _mm_alignr_epi8(tmp, st1, 8);                                  // A B E F
  st1 = _mm_blend_epi16(st1, tmp, 0xF0);                                       // C D G H
  const __m128i save0 = st0, save1 = st1;
  __m128i w[4];
  for (int i = 0; i < 4; ++i)
    w[i] = _mm_shuffle_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(block + 16 * i)), bswap);
  for (int g = 0; g < 16; ++g) {  // 16 groups of 4 rounds
    const __m128i cur = w[g & 3];
    __m128i msg = _mm_add_epi32(cur, _mm_loadu_si128(reinterpret_cast<const __m128i*>(kK + 4 * g)));
    st1 = _mm_sha256rnds2_epu32(st1, st0, msg);
    msg = _mm_shuffle_epi32(msg, 0x0E);
    st0 = _mm_sha256rnds2_epu32(st0, st1, msg);
    // The schedule (sec. 6.2.2 step 1), four words at a time: the next group's words get their
    // W[t-7] and sigma1 terms (msg2) before the previous group's words get their sigma0 (msg1).
    if (g >= 3 && g <= 14) {
      __m128i& next = w[(g + 1) & 3];
      next = _mm_sha256msg2_epu32(_mm_add_epi32(next, _mm_alignr_epi8(cur, w[(g - 1) & 3], 4)), cur);
    }
    if (g >= 1 && g <= 12) w[(g - 1) & 3] = _mm_sha256msg1_epu32(w[(g - 1) & 3], cur);
  }
  st0 = _mm_add_epi32(st0, save0);
  st1 = _mm_add_epi32(st1, save1);
  tmp = _mm_shuffle_epi32(st0, 0x1B);                                          // F E B A
  st1 = _mm_shuffle_epi32(st1, 0xB1);                                          // D C H G
  st0 = _mm_blend_epi16(tmp, st1, 0xF0);                                       // D C B A
  st1 = _mm_alignr_epi8(st1, tmp, 8);                                          // H G F E
  _mm_storeu_si128(reinterpret_cast<__m128i*>(h), st0);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(h + 4), st1);
}

bool cpu_has_sha() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return false;
  const bool sha = (b >> 29) & 1;  // CPUID.(EAX=7,ECX=0):EBX.SHA[bit 29]
  unsigned a1 = 0, b1 = 0, c1 = 0, d1 = 0;
  if (!__get_cpuid(1, &a1, &b1, &c1, &d1)) return false;
  return sha && ((c1 >> 19) & 1) && ((c1 >> 9) & 1);  // SSE4.1, SSSE3
}
const bool kHasSha = cpu_has_sha();
#endif

}  // namespace

bool Sha256::hardware_accelerated() {
#if defined(__x86_64__) && defined(__GNUC__)
  return kHasSha;
#else
  return false;
#endif
}

void Sha256::reset() {
  // Sec. 5.3.3: the first 32 bits of the fractional parts of the square roots of the first 8 primes.
  h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  buf_len_ = 0;
  total_bytes_ = 0;
}

void Sha256::compress(const std::uint8_t* block) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHasSha) {
    compress_shani(h_.data(), block);
    return;
  }
#endif
  compress_portable(block);
}

void Sha256::compress_portable(const std::uint8_t* block) {
  // Step 1: message schedule W_t (words are big-endian, sec. 3.1).
  std::uint32_t w[64];
  for (int t = 0; t < 16; ++t) {
    w[t] = (std::uint32_t{block[4 * t]} << 24) | (std::uint32_t{block[4 * t + 1]} << 16) |
           (std::uint32_t{block[4 * t + 2]} << 8) | std::uint32_t{block[4 * t + 3]};
  }
  for (int t = 16; t < 64; ++t) {
    w[t] = small_sigma1(w[t - 2]) + w[t - 7] + small_sigma0(w[t - 15]) + w[t - 16];
  }
  // Steps 2-3: working variables and the 64 rounds.
  std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
  for (int t = 0; t < 64; ++t) {
    const std::uint32_t t1 = h + big_sigma1(e) + ch(e, f, g) + kK[t] + w[t];
    const std::uint32_t t2 = big_sigma0(a) + maj(a, b, c);
    h = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  // Step 4: the next intermediate hash value.
  h_[0] += a;
  h_[1] += b;
  h_[2] += c;
  h_[3] += d;
  h_[4] += e;
  h_[5] += f;
  h_[6] += g;
  h_[7] += h;
}

void Sha256::update(std::string_view data) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(data.data());
  std::size_t n = data.size();
  total_bytes_ += n;
  if (buf_len_ > 0) {  // top up a partial block first
    const std::size_t take = std::min(n, buf_.size() - buf_len_);
    std::memcpy(buf_.data() + buf_len_, p, take);
    buf_len_ += take;
    p += take;
    n -= take;
    if (buf_len_ < buf_.size()) return;
    compress(buf_.data());
    buf_len_ = 0;
  }
  for (; n >= 64; p += 64, n -= 64) compress(p);  // whole blocks straight from the input
  if (n > 0) std::memcpy(buf_.data(), p, n);
  buf_len_ = n;
}

std::array<std::uint8_t, 32> Sha256::digest() const {
  // Sec. 5.1.1 padding on a copy: a 1 bit, zeros to 448 mod 512 bits, then the 64-bit big-endian
  // message length in bits.
  Sha256 tail = *this;
  const std::uint64_t bits = total_bytes_ * 8;
  static constexpr std::uint8_t kPad[64] = {0x80};
  const std::size_t pad = (buf_len_ < 56) ? 56 - buf_len_ : 120 - buf_len_;
  tail.update(std::string_view(reinterpret_cast<const char*>(kPad), pad));
  char len[8];
  for (int i = 0; i < 8; ++i) len[i] = static_cast<char>(bits >> (56 - 8 * i));
  tail.update(std::string_view(len, 8));

  std::array<std::uint8_t, 32> out{};
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 4; ++k) out[4 * i + k] = static_cast<std::uint8_t>(tail.h_[i] >> (24 - 8 * k));
  }
  return out;
}

std::string Sha256::hex_digest() const {
  static constexpr char kHex[] = "0123456789abcdef";
  const auto d = digest();
  std::string s(64, '0');
  for (std::size_t i = 0; i < d.size(); ++i) {
    s[2 * i] = kHex[d[i] >> 4];
    s[2 * i + 1] = kHex[d[i] & 0xf];
  }
  return s;
}

std::string sha256_hex(std::string_view data) {
  Sha256 h;
  h.update(data);
  return h.hex_digest();
}

}  // namespace wtsim::io
