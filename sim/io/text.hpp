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

/// Double-quoted, with `"` and `\` escaped and control characters as \n, \t, \r or \xNN; whole.
std::string quote_whole(std::string_view text);

/// quote_whole(shorten(text)): what a message quotes of any value, key or cell.
std::string quote(std::string_view text);

}  // namespace wtsim::io
