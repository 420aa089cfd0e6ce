#pragma once
// Text from the user, put into a message: at most a short excerpt, double-quoted, with control
// characters escaped, so one bad value can neither flood the message nor forge a line of it.
#include <cstddef>
#include <string>
#include <string_view>

namespace wtsim::io {

/// Longest input text repeated in a message.
inline constexpr std::size_t kMaxQuoted = 60;

/// `text` cut to kMaxQuoted bytes (never inside a UTF-8 sequence) with "..." where it was cut.
std::string shorten(std::string_view text);

/// Double-quoted, with `"` and `\` escaped and control characters as \n, \t, \r or \xNN, as are
/// bytes that are not part of a valid UTF-8 sequence; whole.
std::string quote_whole(std::string_view text);

/// quote_whole(shorten(text)): what a message quotes of any value, key or cell.
std::string quote(std::string_view text);

/// Length (1 to 4) of the well-formed UTF-8 sequence starting at text[at], or 0 when none starts
/// there: strict (RFC 3629), so overlong forms, surrogates (U+D800..U+DFFF), code points above
/// U+10FFFF, stray continuation bytes and truncated sequences are all 0.
std::size_t utf8_sequence_length(std::string_view text, std::size_t at);

/// Offset of the first byte of `text` that is not part of a well-formed UTF-8 sequence, or
/// std::string_view::npos when the whole text is valid UTF-8.
std::size_t utf8_error_at(std::string_view text);

/// Whether `text` is valid UTF-8 (strict, as utf8_sequence_length): what JSON output demands.
bool valid_utf8(std::string_view text);

}  // namespace wtsim::io
