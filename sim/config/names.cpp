#include "sim/config/names.hpp"

namespace wtsim::sim {

namespace {

bool safe_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '+' || c == '-';
}

std::string describe_char(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (c == '/') return "a '/'";
  if (c == '\\') return "a '\\'";
  if (c == ' ') return "a space";
  if (u >= 0x80) return "a non-ASCII byte";
  if (u < 0x20 || u == 0x7F) return "a control character";
  return std::string("a '") + c + "'";
}

}  // namespace

std::string safe_name_rule() {
  return "a name of 1 to " + std::to_string(kMaxNameBytes) +
         " characters from A-Z a-z 0-9 . _ + - (no leading '.', no '_' at either end, no \"__\")";
}

std::string safe_name_problem(std::string_view name) {
  if (name.empty()) return "an empty name";
  if (name.size() > kMaxNameBytes) return "a name of " + std::to_string(name.size()) + " bytes";
  for (const char c : name)
    if (!safe_char(c)) return describe_char(c);
  if (name.front() == '.') return "a leading '.'";
  if (name.front() == '_' || name.back() == '_') return "a '_' at an end";
  if (name.find("__") != std::string_view::npos) return "\"__\", which joins the parts of a run file's name";
  return "";
}

}  // namespace wtsim::sim
