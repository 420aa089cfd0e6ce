// valid_utf8 and the message excerpts (sim/io/text.hpp) against hand-made byte sequences.
#include "sim/io/text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace wtsim::io {
namespace {

std::string bytes(std::initializer_list<unsigned> b) {
  std::string s;
  for (unsigned c : b) s += static_cast<char>(c);
  return s;
}

TEST(ValidUtf8, AcceptsEveryWellFormedLength) {
  EXPECT_TRUE(valid_utf8(""));
  EXPECT_TRUE(valid_utf8("19-03 fog_analog"));
  EXPECT_TRUE(valid_utf8(bytes({0x00})));                    // U+0000 is a character (JSON escapes it)
  EXPECT_TRUE(valid_utf8(bytes({0xC2, 0x80})));              // U+0080, the smallest 2-byte form
  EXPECT_TRUE(valid_utf8(bytes({0xC3, 0xA9})));              // é
  EXPECT_TRUE(valid_utf8(bytes({0xDF, 0xBF})));              // U+07FF
  EXPECT_TRUE(valid_utf8(bytes({0xE0, 0xA0, 0x80})));        // U+0800, the smallest 3-byte form
  EXPECT_TRUE(valid_utf8(bytes({0xED, 0x9F, 0xBF})));        // U+D7FF, just below the surrogates
  EXPECT_TRUE(valid_utf8(bytes({0xEE, 0x80, 0x80})));        // U+E000, just above them
  EXPECT_TRUE(valid_utf8(bytes({0xEF, 0xBF, 0xBF})));        // U+FFFF
  EXPECT_TRUE(valid_utf8(bytes({0xF0, 0x90, 0x80, 0x80})));  // U+10000, the smallest 4-byte form
  EXPECT_TRUE(valid_utf8(bytes({0xF4, 0x8F, 0xBF, 0xBF})));  // U+10FFFF, the largest code point
}

TEST(ValidUtf8, RefusesOverlongForms) {
  EXPECT_FALSE(valid_utf8(bytes({0xC0, 0xAF})));              // '/' in 2 bytes
  EXPECT_FALSE(valid_utf8(bytes({0xC1, 0xBF})));              // U+007F in 2 bytes
  EXPECT_FALSE(valid_utf8(bytes({0xE0, 0x80, 0xAF})));        // '/' in 3 bytes
  EXPECT_FALSE(valid_utf8(bytes({0xE0, 0x9F, 0xBF})));        // U+07FF in 3 bytes
  EXPECT_FALSE(valid_utf8(bytes({0xF0, 0x80, 0x80, 0xAF})));  // '/' in 4 bytes
  EXPECT_FALSE(valid_utf8(bytes({0xF0, 0x8F, 0xBF, 0xBF})));  // U+FFFF in 4 bytes
}

TEST(ValidUtf8, RefusesSurrogatesAndCodePointsAboveTheRange) {
  EXPECT_FALSE(valid_utf8(bytes({0xED, 0xA0, 0x80})));        // U+D800
  EXPECT_FALSE(valid_utf8(bytes({0xED, 0xBF, 0xBF})));        // U+DFFF
  EXPECT_FALSE(valid_utf8(bytes({0xF4, 0x90, 0x80, 0x80})));  // U+110000
  EXPECT_FALSE(valid_utf8(bytes({0xF5, 0x80, 0x80, 0x80})));  // lead byte F5
  EXPECT_FALSE(valid_utf8(bytes({0xFF})));
  EXPECT_FALSE(valid_utf8(bytes({0xFE})));
}

TEST(ValidUtf8, RefusesStrayAndTruncatedSequences) {
  EXPECT_FALSE(valid_utf8(bytes({0x80})));                    // a continuation byte alone
  EXPECT_FALSE(valid_utf8(bytes({0x41, 0xBF})));
  EXPECT_FALSE(valid_utf8(bytes({0xC3})));                    // é cut after its lead byte
  EXPECT_FALSE(valid_utf8(bytes({0xE2, 0x82})));              // € cut after 2 of 3 bytes
  EXPECT_FALSE(valid_utf8(bytes({0xF0, 0x9F, 0x98})));        // a 4-byte form cut after 3
  EXPECT_FALSE(valid_utf8(bytes({0xC3, 0x41})));              // lead byte, then no continuation
  EXPECT_FALSE(valid_utf8(bytes({0xE2, 0x82, 0x41})));
}

TEST(ValidUtf8, FirstErrorOffset) {
  EXPECT_EQ(utf8_error_at("abc"), std::string_view::npos);
  EXPECT_EQ(utf8_error_at("ab" + bytes({0xC3, 0xA9}) + "c" + bytes({0xFF}) + "d"), 5u);
  EXPECT_EQ(utf8_sequence_length(bytes({0xE2, 0x82, 0xAC}), 0), 3u);  // €
  EXPECT_EQ(utf8_sequence_length(bytes({0xE2, 0x82, 0xAC}), 1), 0u);  // inside it
}

TEST(Quote, EscapesControlsAndInvalidBytesAndKeepsCharacters) {
  EXPECT_EQ(quote("a\nb"), "\"a\\nb\"");
  EXPECT_EQ(quote(bytes({'a', 0xFF, 'b'})), "\"a\\xffb\"");
  EXPECT_EQ(quote(bytes({0xC3, 0xA9})), bytes({'"', 0xC3, 0xA9, '"'}));
  EXPECT_EQ(quote(bytes({0xED, 0xA0, 0x80})), "\"\\xed\\xa0\\x80\"");  // a surrogate, byte by byte
}

TEST(Quote, ExcerptOfALongText) {
  const std::string q = quote(std::string(2 << 20, 'k'));
  EXPECT_EQ(q, "\"" + std::string(kMaxQuoted, 'k') + "...\"");
}

}  // namespace
}  // namespace wtsim::io
