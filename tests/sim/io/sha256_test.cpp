// SHA-256 against the FIPS 180-4 example vectors (NIST "Examples with Intermediate Values",
// SHA256.pdf, and the long-message vector of FIPS 180-2 appendix B.3), plus padding boundaries.
#include "sim/io/sha256.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>

namespace wtsim::io {
namespace {

TEST(Sha256, OneBlockMessageAbc) {
  // FIPS 180-4 example, one block: "abc".
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, TwoBlockMessage448Bits) {
  // FIPS 180-4 example, two blocks: the 448-bit message leaves no room for the length in block 1.
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, TwoBlockMessage896Bits) {
  // FIPS 180-2 additional vector (the SHA-512 two-block example text, 896 bits).
  EXPECT_EQ(sha256_hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                       "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, EmptyMessage) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256().hex_digest(), sha256_hex(""));
}

TEST(Sha256, OneMillionA) {
  // FIPS 180-2 appendix B.3: 10^6 repetitions of 'a'.
  const std::string expected = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), expected);
  // The same fed incrementally in uneven pieces (1000 × 999 + 1000 bytes).
  Sha256 h;
  const std::string piece(999, 'a');
  for (int i = 0; i < 1000; ++i) h.update(piece);
  h.update(std::string(1000, 'a'));
  EXPECT_EQ(h.hex_digest(), expected);
}

TEST(Sha256, PaddingBoundaries) {
  // Messages of 'a' around the 55/56 and 64-byte block boundaries of the sec. 5.1.1 padding;
  // expected values from coreutils sha256sum.
  const std::pair<std::size_t, const char*> cases[] = {
      {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
      {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
      {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
      {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
      {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
      {119, "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"},
      {120, "2f3d335432c70b580af0e8e1b3674a7c020d683aa5f73aaaedfdc55af904c21c"},
  };
  for (const auto& [n, hex] : cases) EXPECT_EQ(sha256_hex(std::string(n, 'a')), hex) << n << " bytes";
}

TEST(Sha256, SplitPointDoesNotMatter) {
  // Every way of cutting a 200-byte message in two gives the one-shot digest.
  std::string msg;
  for (int i = 0; i < 200; ++i) msg.push_back(static_cast<char>(i * 37 + 11));
  const std::string whole = sha256_hex(msg);
  for (std::size_t cut = 0; cut <= msg.size(); ++cut) {
    Sha256 h;
    h.update(std::string_view(msg).substr(0, cut));
    h.update(std::string_view(msg).substr(cut));
    EXPECT_EQ(h.hex_digest(), whole) << "cut at " << cut;
  }
}

TEST(Sha256, DigestMidStreamDoesNotDisturbTheState) {
  Sha256 h;
  h.update("ab");
  EXPECT_EQ(h.hex_digest(), sha256_hex("ab"));
  h.update("c");
  EXPECT_EQ(h.hex_digest(), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  h.reset();
  EXPECT_EQ(h.hex_digest(), sha256_hex(""));
}

}  // namespace
}  // namespace wtsim::io
