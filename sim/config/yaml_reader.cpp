#include "sim/config/yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <string_view>
#include <sstream>
#include <system_error>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "sim/io/text.hpp"

namespace wtsim::yamlcfg {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxDepth = 64;                 // the root mapping is level 1
constexpr int kMaxIncludeDepth = 32;          // files open at once: the root, its include, ...
constexpr std::size_t kMaxFileName = 4096;    // PATH_MAX: an include's file name
constexpr std::size_t kMaxNodes = 1'000'000;  // over all files and overrides, aliases expanded
// The real config files are a few KB. The cap bounds what the parser may allocate, and is
// checked before anything is read, so a huge or endless file is refused at once.
constexpr std::uintmax_t kMaxFileBytes = 4u << 20;

// ---------------------------------------------------------------------------------------------
// Message text

using io::quote;
using io::quote_whole;
using io::shorten;

// Text from the input as a message shows it outside quotes (a key in a key path, a --set
// override as its place): as written when short, printable and UTF-8, else as a quoted excerpt,
// so that a 2 MB key or one with a newline can neither flood a message nor forge a line of it.
std::string shown_text(const std::string& text) {
  const bool plain = text.size() <= io::kMaxQuoted && io::valid_utf8(text) &&
                     std::none_of(text.begin(), text.end(), [](char c) {
                       const auto u = static_cast<unsigned char>(c);
                       return u < 0x20 || u == 0x7F || c == '"' || c == '\\';
                     });
  return plain ? text : quote(text);
}

std::string join_key(const std::string& path, const std::string& key) {
  return path.empty() ? shown_text(key) : path + "." + shown_text(key);
}

// Shortest text that reads back as the same double (locale independent).
std::string format_number(double x) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, result.ptr);
}

std::string count_items(std::size_t n, const char* singular, const char* plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

std::string join_list(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); });
  return s;
}

// ---------------------------------------------------------------------------------------------
// Number syntax. Only plain decimal literals count as numbers: YAML 1.1 and 1.2 disagree on
// 010, 0o7, yes, ... and a config value must not change meaning with the parser's schema.

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// [-+]? (0 | [1-9][0-9]*)? (\.[0-9]*)? ([eE][-+]?[0-9]+)?  with at least one mantissa digit.
bool is_decimal_number(const std::string& s) {
  const std::size_t n = s.size();
  std::size_t i = 0;
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t mantissa_digits = 0;
  if (i < n && s[i] == '0') {
    ++i;
    ++mantissa_digits;
    if (i < n && is_digit(s[i])) return false;  // leading zero
  } else {
    while (i < n && is_digit(s[i])) ++i, ++mantissa_digits;
  }
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && is_digit(s[i])) ++i, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    if (i == n || !is_digit(s[i])) return false;
    while (i < n && is_digit(s[i])) ++i;
  }
  return i == n;
}

// [-+]? (0 | [1-9][0-9]*)
bool is_decimal_integer(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  if (i == s.size()) return false;
  if (s[i] == '0') return i + 1 == s.size();
  return std::all_of(s.begin() + static_cast<std::ptrdiff_t>(i), s.end(), is_digit);
}

// A plain scalar as shown after "found": numbers bare, look-alikes bare with the reason they are
// refused, anything else quoted.
std::string describe_plain(const std::string& t) {
  if (is_decimal_number(t)) return shorten(t);
  const bool signed_text = !t.empty() && (t[0] == '+' || t[0] == '-');
  const std::string body = lower(signed_text ? t.substr(1) : t);
  const auto rest_in = [&](std::size_t from, const char* chars) {
    return body.size() > from && body.find_first_not_of(chars, from) == std::string::npos;
  };
  if (body.rfind("0x", 0) == 0 && rest_in(2, "0123456789abcdef"))
    return shorten(t) + " (hexadecimal; write a decimal number)";
  if (body.rfind("0o", 0) == 0 && rest_in(2, "01234567")) return shorten(t) + " (octal; write a decimal number)";
  if (body.rfind("0b", 0) == 0 && rest_in(2, "01")) return shorten(t) + " (binary; write a decimal number)";
  if (body.size() > 1 && body[0] == '0' && is_digit(body[1]) && is_decimal_number("1" + body.substr(1)))
    return shorten(t) + " (leading zero, which YAML 1.1 reads as octal; write a decimal number)";
  if (body == ".nan" || body == ".inf" || body == "nan" || body == "inf" || body == "infinity")
    return t + " (non-finite)";
  if (t == "true" || t == "false") return t + " (a boolean)";
  static const std::unordered_set<std::string> yaml11_booleans = {"y",  "n",   "yes",  "no",
                                                                  "on", "off", "true", "false"};
  if (!signed_text && yaml11_booleans.count(body) != 0) return t + " (a YAML 1.1 boolean)";
  return quote(t);
}

std::string describe(const Value& v) {
  switch (v.kind) {
    case Value::Kind::null:
      return "null";
    case Value::Kind::sequence:
      return v.items.empty() ? "an empty sequence" : "a sequence";
    case Value::Kind::mapping:
      return v.entries.empty() ? "an empty mapping" : "a mapping";
    case Value::Kind::scalar:
      break;
  }
  if (!v.quoted) return describe_plain(v.text);
  const bool looks_typed = is_decimal_number(v.text) || v.text == "true" || v.text == "false";
  return quote(v.text) + (looks_typed ? " (a quoted string; remove the quotes)" : "");
}

std::string describe_length(const Value& v) {
  if (v.kind != Value::Kind::sequence) return describe(v);
  return v.items.empty() ? "an empty sequence"
                         : "a sequence of " + count_items(v.items.size(), "item", "items");
}

std::string compose(const Mark& mark, const std::string& key_path, const std::string& detail) {
  return to_string(mark) + ": " + (key_path.empty() ? "" : key_path + ": ") + detail;
}

std::string too_many_nodes() {
  const std::string n = std::to_string(kMaxNodes);
  return "expected at most " + n + " YAML nodes, found more than " + n + " (aliases count at every use)";
}

std::string too_deep(const std::string& note) {
  const std::string n = std::to_string(kMaxDepth);
  return "expected nesting of at most " + n + " levels, found a value nested deeper than " + n + " levels" + note;
}

[[noreturn]] void fail_value(const Value& v, const std::string& path, const std::string& expected,
                             const std::string& found) {
  throw ConfigError(v.mark, path, "expected " + expected + ", found " + found);
}

// ---------------------------------------------------------------------------------------------
// Scalar conversion

std::string number_expectation(const Bounds& b) {
  const std::string range = b.describe();
  return range.empty() ? "a number" : "a number " + range;
}

double read_number(const Value& v, const std::string& path, const Bounds& b) {
  const std::string expected = number_expectation(b);
  if (v.kind != Value::Kind::scalar || v.quoted || !is_decimal_number(v.text))
    fail_value(v, path, expected, describe(v));
  const char* first = v.text.data();
  const char* const last = first + v.text.size();
  if (*first == '+') ++first;  // from_chars takes no plus sign
  double x = 0.0;
  const auto [end, ec] = std::from_chars(first, last, x);
  if (ec == std::errc::result_out_of_range)
    fail_value(v, path, expected, shorten(v.text) + " (outside the range of a double)");
  if (ec != std::errc() || end != last) fail_value(v, path, expected, describe(v));
  if (!b.contains(x)) fail_value(v, path, expected, shorten(v.text));
  return x;
}

std::string integer_expectation(std::int64_t lo, std::int64_t hi) {
  constexpr auto kMin = std::numeric_limits<std::int64_t>::min();
  constexpr auto kMax = std::numeric_limits<std::int64_t>::max();
  if (lo == kMin && hi == kMax) return "an integer";
  if (hi == kMax) return "an integer >= " + std::to_string(lo);
  if (lo == kMin) return "an integer <= " + std::to_string(hi);
  return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

std::int64_t read_integer(const Value& v, const std::string& path, std::int64_t lo, std::int64_t hi) {
  const std::string expected = integer_expectation(lo, hi);
  if (v.kind != Value::Kind::scalar || v.quoted) fail_value(v, path, expected, describe(v));
  if (!is_decimal_integer(v.text)) {
    if (is_decimal_number(v.text)) fail_value(v, path, expected, shorten(v.text) + " (not an integer)");
    fail_value(v, path, expected, describe(v));
  }
  const char* first = v.text.data();
  const char* const last = first + v.text.size();
  if (*first == '+') ++first;
  std::int64_t x = 0;
  const auto [end, ec] = std::from_chars(first, last, x);
  if (ec == std::errc::result_out_of_range)
    fail_value(v, path, expected, shorten(v.text) + " (outside the 64-bit integer range)");
  if (ec != std::errc() || end != last) fail_value(v, path, expected, describe(v));
  if (x < lo || x > hi) fail_value(v, path, expected, v.text);
  return x;
}

bool read_boolean(const Value& v, const std::string& path) {
  if (v.kind == Value::Kind::scalar && !v.quoted) {
    if (v.text == "true") return true;
    if (v.text == "false") return false;
  }
  fail_value(v, path, "true or false", describe(v));
}

std::string read_string(const Value& v, const std::string& path) {
  if (v.kind != Value::Kind::scalar) fail_value(v, path, "a string", describe(v));
  return v.text;
}

std::string choice_expectation(const std::vector<std::string>& allowed) {
  return "one of: " + join_list(allowed);
}

std::string read_choice(const Value& v, const std::string& path, const std::vector<std::string>& allowed) {
  const std::string expected = choice_expectation(allowed);
  if (v.kind != Value::Kind::scalar) fail_value(v, path, expected, describe(v));
  if (std::find(allowed.begin(), allowed.end(), v.text) == allowed.end())
    fail_value(v, path, expected, quote(v.text));
  return v.text;
}

std::string vec3_expectation(const Bounds& b) {
  const std::string range = b.describe();
  return "a sequence of 3 numbers" + (range.empty() ? "" : " " + range);
}

Eigen::Vector3d read_vec3(const Value& v, const std::string& path, const Bounds& b) {
  const std::string expected = vec3_expectation(b);
  if (v.kind != Value::Kind::sequence) fail_value(v, path, expected, describe(v));
  if (v.items.size() != 3) fail_value(v, path, expected, describe_length(v));
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i)
    out[i] = read_number(v.items[static_cast<std::size_t>(i)], path + "[" + std::to_string(i) + "]", b);
  return out;
}

Bounds make_bounds(double lo, double hi, bool lo_open, bool hi_open) {
  if (!(lo <= hi)) throw std::invalid_argument("yamlcfg::Bounds: lo must not exceed hi (nor be NaN)");
  return Bounds{lo, hi, lo_open, hi_open};
}

// ---------------------------------------------------------------------------------------------
// Loading

// Where the nodes being converted come from. Override values have no useful line/column of
// their own, so all of them point at the --set text.
struct Source {
  std::string name;
  bool fixed = false;

  Mark at(const YAML::Mark& m) const {
    if (fixed || m.line < 0) return Mark{name, 0, 0};
    return Mark{name, m.line + 1, m.column + 1};
  }
};

// Copies a yaml-cpp tree into Values, enforcing the structural rules on the way.
class Converter {
 public:
  Converter(const Source& source, std::size_t& node_count, std::string path, int depth)
      : source_(source), node_count_(node_count), path_(std::move(path)), base_depth_(depth) {}

  Value run(const YAML::Node& node);

 private:
  std::size_t count(const YAML::Node& y, int depth, std::size_t budget);
  void note_overflow();
  Value convert(const YAML::Node& y, int depth);
  void check_tag(const YAML::Node& y, const Mark& mark) const;
  static void check_utf8(const std::string& text, const Mark& mark, const std::string& path, const char* what);
  void open(const YAML::Node& y, const Mark& mark);

  const Source& source_;
  std::size_t& node_count_;
  std::string path_;  // key path of the node being converted, for messages
  int base_depth_;
  // Collections on the current path. yaml-cpp resolves `&x [*x]` into a node that contains
  // itself, so an alias naming an open collection would recurse forever.
  std::vector<YAML::Node> open_;
  // count()'s walk: the path to the node being counted, and where the budget ran out.
  struct Level {
    std::size_t path_len;  // count_path_'s length with this level's "key" or "[i]" appended
    bool index;
    YAML::Mark mark;
  };
  std::string count_path_;
  std::vector<Level> count_levels_;
  std::optional<std::pair<std::string, YAML::Mark>> overflow_;
};

Value Converter::run(const YAML::Node& node) {
  // Count before copying, so that an alias bomb is refused without first allocating a million
  // nodes. convert() counts again, as a safety net; keys are not counted by either.
  const std::size_t budget = kMaxNodes - node_count_;
  count_path_ = path_;
  if (count(node, base_depth_, budget) > budget) {
    if (overflow_) throw ConfigError(source_.at(overflow_->second), overflow_->first, too_many_nodes());
    throw ConfigError(source_.at(node.Mark()), path_, too_many_nodes());
  }
  return convert(node, base_depth_);
}

// Where the count went over: the mapping keys down to the first sequence index, e.g. cases[3] or
// the anchored entry of an alias bomb that expands past the limit, rather than the long index
// chain inside it where the count happened to run out.
void Converter::note_overflow() {
  if (overflow_ || count_levels_.empty()) return;
  std::size_t cut = 0;
  while (cut + 1 < count_levels_.size() && !count_levels_[cut + 1].index) ++cut;
  if (count_levels_[0].index) cut = 0;
  overflow_.emplace(count_path_.substr(0, count_levels_[cut].path_len), count_levels_[cut].mark);
}

// Nodes that `y` expands to, stopping once over `budget`. Too deep or cyclic parts are not
// followed: convert() reports them with their key path.
std::size_t Converter::count(const YAML::Node& y, int depth, std::size_t budget) {
  std::size_t n = 1;
  if (depth > kMaxDepth || !(y.IsSequence() || y.IsMap())) return n;
  for (const YAML::Node& o : open_)
    if (o.is(y)) return n;
  open_.push_back(y);
  const bool is_map = y.IsMap();
  const std::size_t len = count_path_.size();
  std::size_t i = 0;
  for (auto it = y.begin(); it != y.end() && n <= budget; ++it, ++i) {
    const auto item = *it;  // a copy: yaml-cpp's iterator hands out temporaries
    const YAML::Node child = is_map ? item.second : item;
    if (is_map)
      count_path_ = join_key(count_path_, item.first.IsScalar() ? item.first.Scalar() : std::string("?"));
    else
      count_path_ += "[" + std::to_string(i) + "]";
    count_levels_.push_back(Level{count_path_.size(), !is_map, child.Mark()});
    n += count(child, depth + 1, budget - n);
    if (n > budget) note_overflow();
    count_levels_.pop_back();
    count_path_.resize(len);
  }
  open_.pop_back();
  return n;
}

void Converter::check_tag(const YAML::Node& y, const Mark& mark) const {
  // yaml-cpp reports "?" for plain nodes, "!" for quoted scalars, "" for nulls; anything else was
  // written by the user (!!str, !include, ...) and would be silently ignored by the accessors.
  const std::string& tag = y.Tag();
  if (!tag.empty() && tag != "?" && tag != "!")
    throw ConfigError(mark, path_, "expected a value without a YAML tag, found the tag " + tag);
}

// Every string of the config may reach a JSON file (the manifest) or a message: it must be
// UTF-8. A file's bytes are mostly checked here; a double-quoted "\\uD800" escape too.
void Converter::check_utf8(const std::string& text, const Mark& mark, const std::string& path, const char* what) {
  const std::size_t at = io::utf8_error_at(text);
  if (at == std::string::npos) return;
  throw ConfigError(mark, path,
                    std::string("expected ") + what + " in UTF-8, found " + quote(text) + " (not UTF-8 from byte " +
                        std::to_string(at + 1) + " on)");
}

void Converter::open(const YAML::Node& y, const Mark& mark) {
  for (const YAML::Node& o : open_)
    if (o.is(y))
      throw ConfigError(mark, path_,
                        "expected a value that does not contain itself, found an alias cycle (an alias refers "
                        "to a node that contains it)");
  open_.push_back(y);
}

Value Converter::convert(const YAML::Node& y, int depth) {
  const Mark mark = source_.at(y.Mark());
  if (++node_count_ > kMaxNodes)
    throw ConfigError(mark, path_, too_many_nodes());
  if (depth > kMaxDepth)
    throw ConfigError(mark, path_, too_deep(""));
  check_tag(y, mark);

  Value v;
  v.mark = mark;
  switch (y.Type()) {
    case YAML::NodeType::Null:
      return v;
    case YAML::NodeType::Scalar:
      check_utf8(y.Scalar(), mark, path_, "a value");
      v.kind = Value::Kind::scalar;
      v.text = y.Scalar();
      v.quoted = y.Tag() == "!";
      return v;
    case YAML::NodeType::Sequence: {
      open(y, mark);
      v.kind = Value::Kind::sequence;
      const std::size_t len = path_.size();
      std::size_t i = 0;
      for (const YAML::Node& item : y) {
        path_ += "[" + std::to_string(i++) + "]";
        v.items.push_back(convert(item, depth + 1));
        path_.resize(len);
      }
      open_.pop_back();
      return v;
    }
    case YAML::NodeType::Map: {
      open(y, mark);
      v.kind = Value::Kind::mapping;
      const std::size_t len = path_.size();
      // yaml-cpp 0.7 keeps duplicate keys as separate pairs and lookups see only the first.
      std::unordered_map<std::string, std::size_t> index;
      // Range-for keeps each pair alive; yaml-cpp's it->first would point into a dead proxy.
      for (const auto& pair : y) {
        const YAML::Node& k = pair.first;
        const Mark key_mark = source_.at(k.Mark());
        if (!k.IsScalar()) {
          const char* kind = k.IsNull() ? "null" : k.IsSequence() ? "a sequence" : "a mapping";
          throw ConfigError(key_mark, path_, std::string("expected a scalar key, found ") + kind);
        }
        check_tag(k, key_mark);
        const std::string key = k.Scalar();
        check_utf8(key, key_mark, path_, "a key");
        path_ = join_key(path_, key);
        const auto [pos, inserted] = index.emplace(key, v.entries.size());
        if (!inserted)
          throw ConfigError(
              key_mark, path_,
              "duplicate key (first defined at " + to_string(v.entries[pos->second].key_mark) + ")");
        Value value = convert(pair.second, depth + 1);
        // An empty value gets the mark of the token after it, often on the next line.
        if (value.kind == Value::Kind::null) value.mark = key_mark;
        v.entries.push_back(Entry{key, key_mark, std::move(value)});
        path_.resize(len);
      }
      open_.pop_back();
      return v;
    }
    case YAML::NodeType::Undefined:
      break;
  }
  throw ConfigError(mark, path_, "undefined YAML node");
}

// Counts documents without building nodes.
class DocumentCounter : public YAML::EventHandler {
 public:
  int documents = 0;
  YAML::Mark second;

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents == 2) second = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// Converts yaml-cpp's exceptions, whose marks are 0-based, into ConfigErrors.
template <class F>
auto with_yaml_errors(const Source& source, const std::string& key_path, F&& f) {
  try {
    return f();
  } catch (const YAML::DeepRecursion& e) {
    throw ConfigError(source.at(e.mark), key_path,
                      too_deep(" (the YAML parser gave up)"));
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source.at(e.mark), key_path, "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source.at(e.mark), key_path, "YAML error: " + e.msg);
  }
}

// The first document of a --set value (text from the command line, not a file).
YAML::Node parse_document(const std::string& text, const Source& source, const std::string& key_path) {
  return with_yaml_errors(source, key_path, [&] {
    std::istringstream in(text);
    return YAML::Load(in);
  });
}

// The first document of a config file's bytes: those read_bytes() read once and the digest
// covers, so that the digest describes what was parsed even if the file changes meanwhile.
// YAML::Load of a string runs the single-document parser YAML::LoadFile runs on the open file
// (not yaml-cpp 0.7's multi-document loader, which can exhaust memory on some one-byte inputs).
YAML::Node parse_file(const std::string& bytes, const Source& source) {
  return with_yaml_errors(source, "", [&] { return YAML::Load(bytes); });
}

// Refuses a second document, which YAML::Load would drop silently. Called after the root's type
// check, whose message is the more useful one for junk such as a lone ",".
void check_single_document(const std::string& text, const Source& source, const std::string& key_path) {
  const DocumentCounter counter = with_yaml_errors(source, key_path, [&] {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCounter c;
    while (c.documents < 2 && parser.HandleNextDocument(c)) {
    }
    return c;
  });
  if (counter.documents > 1)
    throw ConfigError(source.at(counter.second), key_path,
                      "expected a single YAML document, found a second one");
}

// yaml-cpp's scanner keeps every token of a flow collection that might still turn out to be a
// mapping key, so 4 MiB of "[[[[..." costs about 1 GB before its parser's depth guard is reached.
// A lexical count of the '[' and '{' open at once, outside quotes and comments, refuses such text
// first. It is deliberately loose (a bracket inside a plain or block scalar counts too), so only
// text far beyond the real nesting limit trips it.
constexpr int kMaxOpenBrackets = 4 * kMaxDepth;

void check_open_brackets(const std::string& text, const Source& source, const std::string& key_path) {
  int open = 0;
  char quote = 0;  // the quote character of the quoted scalar being read, or 0
  char prev = '\n';
  for (std::size_t i = 0; i < text.size(); prev = text[i], ++i) {
    const char c = text[i];
    if (quote == '"') {
      if (c == '\\' && i + 1 < text.size()) ++i;  // the escaped character
      else if (c == '"') quote = 0;
    } else if (quote == '\'') {
      if (c == '\'' && i + 1 < text.size() && text[i + 1] == '\'') ++i;  // '' stands for one quote
      else if (c == '\'') quote = 0;
    } else if (c == '#' && (prev == ' ' || prev == '\t' || prev == '\n')) {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;  // a comment, to its line end
    } else if ((c == '"' || c == '\'') && std::string_view(" \t\n[{,:-?").find(prev) != std::string_view::npos) {
      quote = c;
    } else if ((c == '[' || c == '{') && ++open > kMaxOpenBrackets) {
      YAML::Mark at;
      at.pos = static_cast<int>(i);
      at.line = static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(i), '\n'));
      at.column = static_cast<int>(i - (text.rfind('\n', i) == std::string::npos ? 0 : text.rfind('\n', i) + 1));
      throw ConfigError(source.at(at), key_path,
                        too_deep(" (more than " + std::to_string(kMaxOpenBrackets) +
                                 " '[' or '{' open at once, refused before parsing)"));
    } else if ((c == ']' || c == '}') && open > 0) {
      --open;
    }
  }
}

std::string mebibytes(std::uintmax_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(bytes) / (1u << 20));
  return buf;
}

// The file's bytes, refusing anything but a regular file of at most kMaxFileBytes before reading
// (a device such as /dev/zero or a FIFO would otherwise be read without end).
std::string read_bytes(const std::string& name, const Mark& site, const std::string& site_path) {
  std::error_code ec;
  const auto status = fs::status(name, ec);
  if (!fs::exists(status))
    throw ConfigError(site, site_path, "cannot open " + quote_whole(name) + ": no such file");
  if (fs::is_directory(status))
    throw ConfigError(site, site_path, "cannot open " + quote_whole(name) + ": a directory");
  if (!fs::is_regular_file(status))
    throw ConfigError(site, site_path,
                      "expected a regular file, found " + quote_whole(name) + ", a device, socket or pipe");
  // An included file's error points at its include line, so it names the file too.
  const std::string which = site.file == name ? "" : " in " + quote_whole(name);
  const std::string expected = "expected a config file of at most " + std::to_string(kMaxFileBytes >> 20) + " MiB";
  const std::uintmax_t size = fs::file_size(name, ec);
  if (!ec && size > kMaxFileBytes) throw ConfigError(site, site_path, expected + ", found " + mebibytes(size) + which);
  std::ifstream in(name, std::ios::binary);
  if (!in) throw ConfigError(site, site_path, "cannot open " + quote_whole(name) + ": not readable");
  // Bounded also if the file grows after the size check.
  std::string bytes;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    bytes.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > kMaxFileBytes)
      throw ConfigError(site, site_path, expected + ", found a larger file (it grew while being read)" + which);
  }
  if (in.bad()) throw ConfigError(site, site_path, "cannot read " + quote_whole(name));
  return bytes;
}

// A null root as the user wrote it: "~", "null", or junk such as a lone "," that yaml-cpp
// reads as an empty value, which "found null" alone would not explain.
std::string null_text(const std::string& bytes, const YAML::Mark& mark) {
  if (mark.pos < 0 || static_cast<std::size_t>(mark.pos) >= bytes.size()) return "null";
  const std::size_t from = static_cast<std::size_t>(mark.pos);
  std::string text = bytes.substr(from, std::min(bytes.find('\n', from), bytes.size()) - from);
  if (const std::size_t hash = text.find(" #"); hash != std::string::npos) text.resize(hash);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) text.pop_back();
  if (text.empty()) return "null";
  return quote(text) + " (which YAML reads as null)";
}

// Same file reached by different spellings must compare equal for the cycle check.
std::string file_identity(const std::string& name) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(name, ec);
  if (!ec) return canonical.string();
  return fs::absolute(name, ec).lexically_normal().string();
}

struct Include {
  std::string name;  // resolved against the including file's directory
  Mark mark;
  std::string path;  // "include" or "include[i]"
};

// One step of an override key path: a mapping key or a sequence index.
struct Step {
  std::string key;
  std::size_t index = 0;
  bool is_index = false;
};

std::vector<Step> parse_key_path(const std::string& key_path, const Mark& at, bool set_text);
bool matches_any(const std::vector<std::string>& patterns, const std::string& key_path);
Value& step_into_path(Value& parent, const Step& step, std::string& shown, const Mark& at,
                      const std::vector<std::string>& optional);

// `{scale: k}` or `{add: d}`: a change relative to the number already there.
bool is_relative(const Value& v) {
  return v.kind == Value::Kind::mapping && v.entries.size() == 1 &&
         (v.entries[0].key == "scale" || v.entries[0].key == "add");
}

void apply_relative(Value& target, const Value& change, const std::string& path, const Mark& at) {
  const Entry& e = change.entries[0];
  const bool scale = e.key == "scale";
  const double k = read_number(e.value, path + "." + e.key, Bounds::any());
  if (target.kind != Value::Kind::scalar || target.quoted || !is_decimal_number(target.text))
    throw ConfigError(at, path,
                      std::string("expected a number to ") + (scale ? "scale ({scale: k} multiplies it)" : "add to ({add: d})") +
                          ", found " + describe(target));
  const double x = read_number(target, path, Bounds::any());
  const double y = scale ? x * k : x + k;
  if (!std::isfinite(y))
    throw ConfigError(at, path, "expected a finite result of the relative change, found " + format_number(y));
  target.text = format_number(y);
  target.mark = at;  // a range error in the result points at the change
}

// Merges a file's own entry into the entry of the same key it includes, which becomes the merged
// one: mappings key by key, at any depth; the top-level `cases:` list appended; anything else in
// both is refused, naming both places.
void merge_included(Entry& inc, Entry& own, const std::string& path, bool top_level) {
  Value& a = inc.value;
  Value& b = own.value;
  if (a.kind == Value::Kind::mapping && b.kind == Value::Kind::mapping) {
    std::unordered_map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < a.entries.size(); ++i) index.emplace(a.entries[i].key, i);
    for (Entry& e : b.entries) {
      const auto it = index.find(e.key);
      if (it == index.end()) {
        index.emplace(e.key, a.entries.size());
        a.entries.push_back(std::move(e));
      } else {
        merge_included(a.entries[it->second], e, join_key(path, e.key), false);
      }
    }
    return;
  }
  if (top_level && inc.key == "cases" && a.kind == Value::Kind::sequence && b.kind == Value::Kind::sequence) {
    for (Value& item : b.items) a.items.push_back(std::move(item));
    return;
  }
  // Reported in the including file, where the user wrote the second one.
  throw ConfigError(own.key_mark, path,
                    std::string(top_level ? "top-level key" : "key") + " defined twice: here and at " +
                        to_string(inc.key_mark) + ", in a file this one includes (change an included value through "
                        "overrides:, e.g. overrides: {" + path + ": ...})");
}

/// The trees of the files loaded cleanly in this process, by name and bytes (at most 64; the
/// oldest half dropped beyond). Thread-safe: montecarlo loads on several threads.
class ParsedFiles {
 public:
  struct Hit {
    Value root;
    std::size_t nodes = 0;
  };
  static ParsedFiles& instance() {
    static ParsedFiles p;
    return p;
  }
  std::optional<Hit> find(const std::string& name, const std::string& bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& e : entries_)
      if (e.name == name && e.bytes == bytes) return Hit{e.root, e.nodes};
    return std::nullopt;
  }
  void store(const std::string& name, const std::string& bytes, const Value& root, std::size_t nodes) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (entries_.size() >= 64) entries_.erase(entries_.begin(), entries_.begin() + 32);
    entries_.push_back({name, bytes, root, nodes});
  }

 private:
  struct Entry {
    std::string name, bytes;
    Value root;
    std::size_t nodes;
  };
  std::mutex mutex_;
  std::vector<Entry> entries_;
};

class Loader {
 public:
  Loader(Loaded& out, const std::vector<std::string>& optional_mappings, const std::vector<std::string>& new_keys)
      : out_(out), optional_(optional_mappings), new_keys_(new_keys) {}

  Value load_file(const std::string& name, const Mark& site, const std::string& site_path);
  void apply_override(Value& root, const std::string& text);
  /// Every file's `overrides:` entries, in the order they apply (an included file's first).
  const std::vector<Entry>& file_overrides() const { return file_overrides_; }
  std::size_t& node_count() { return node_count_; }
  /// The resolve step's copies, which an override reaches too (Editor::propagate), and the key
  /// paths edited explicitly so far (the files' overrides, then each --set), which it leaves.
  std::vector<CopiedSubtree>& copies() { return copies_; }
  std::vector<std::string>& kept() { return kept_; }
  /// Schema::sequence_root_key: the root file may be a sequence, read as {key: sequence}.
  void set_sequence_root_key(std::string key) { sequence_root_key_ = std::move(key); }

 private:
  std::vector<Include> take_includes(Value& root, const std::string& file) const;
  /// The rest of load_file once the file's own tree is there: its includes and overrides.
  Value finish_file(Value root, const std::string& name, const std::string& id);
  void take_overrides(Value& root, std::vector<Entry>& into) const;
  Value& step_into(Value& parent, const Step& step, std::string& shown, const Mark& at) const {
    return step_into_path(parent, step, shown, at, optional_);
  }

  Loaded& out_;
  const std::vector<std::string>& optional_;
  const std::vector<std::string>& new_keys_;
  std::size_t node_count_ = 0;
  std::vector<CopiedSubtree> copies_;
  std::vector<std::string> kept_;
  std::vector<Entry> file_overrides_;
  std::vector<std::pair<std::string, std::string>> open_files_;  // (identity, name), include chain
  std::unordered_map<std::string, std::string> done_files_;      // identity -> name
  std::string sequence_root_key_;
};

Value Loader::load_file(const std::string& name, const Mark& site, const std::string& site_path) {
  const std::string id = file_identity(name);
  for (std::size_t i = 0; i < open_files_.size(); ++i) {
    if (open_files_[i].first != id) continue;
    std::string chain;
    for (std::size_t j = i; j < open_files_.size(); ++j) chain += open_files_[j].second + " -> ";
    throw ConfigError(site, site_path,
                      "expected a file that is not already being read, found an include cycle: " + chain + name);
  }
  if (const auto it = done_files_.find(id); it != done_files_.end())
    throw ConfigError(
        site, site_path,
        "file " + quote_whole(name) + " is included twice (first as " + quote_whole(it->second) + ")");
  // Each level is one frame of this recursion and one open file: bounded before it grows.
  if (open_files_.size() >= static_cast<std::size_t>(kMaxIncludeDepth)) {
    std::string chain;
    for (std::size_t j = 0; j < open_files_.size(); ++j) {
      if (j == 3 && open_files_.size() > 6) {
        chain += "... -> ";
        j = open_files_.size() - 3;
      }
      chain += quote_whole(open_files_[j].second) + " -> ";
    }
    throw ConfigError(site, site_path,
                      "expected includes nested at most " + std::to_string(kMaxIncludeDepth) +
                          " files deep, found a deeper include chain: " + chain + quote_whole(name));
  }

  const std::string bytes = read_bytes(name, site, site_path);
  out_.files.push_back(name);
  out_.digest_material += "file " + std::to_string(name.size()) + ":" + name + " " +
                          std::to_string(bytes.size()) + ":" + bytes + "\n";

  const Source source{name, false};
  // A file read before in this process with the same name and bytes: its tree again, without
  // parsing (montecarlo loads the configuration once per sample; yaml-cpp's scanner was a fifth of
  // that). Only files that loaded cleanly are kept, so every check they passed holds again.
  if (auto hit = ParsedFiles::instance().find(name, bytes)) {
    node_count_ += hit->nodes;
    if (node_count_ > kMaxNodes) throw ConfigError(Mark{name, 1, 1}, "", too_many_nodes());
    open_files_.emplace_back(id, name);
    return finish_file(std::move(hit->root), name, id);
  }
  check_open_brackets(bytes, source, "");
  const YAML::Node doc = parse_file(bytes, source);
  if (doc.IsSequence() && !sequence_root_key_.empty() && open_files_.empty()) {
    // A list at the root of the root file: the short form of {key: list}, its items' paths key[i].
    check_single_document(bytes, source, "");
    Value root;
    root.kind = Value::Kind::mapping;
    root.mark = source.at(doc.Mark());
    root.entries.push_back(Entry{sequence_root_key_, root.mark,
                                 Converter(source, node_count_, sequence_root_key_, 2).run(doc)});
    return root;
  }
  if (!doc.IsMap()) {
    const std::string expected = "expected a mapping at the root, found ";
    if (doc.IsNull() && doc.Mark().line < 0)
      throw ConfigError(Mark{name, 1, 1}, "", expected + "an empty document");
    if (doc.IsNull())
      throw ConfigError(source.at(doc.Mark()), "", expected + null_text(bytes, doc.Mark()));
    throw ConfigError(source.at(doc.Mark()), "",
                      expected + (doc.IsSequence() ? std::string("a sequence") : "the scalar " + quote(doc.Scalar())));
  }
  check_single_document(bytes, source, "");

  open_files_.emplace_back(id, name);
  const std::size_t nodes_before = node_count_;
  Value root = Converter(source, node_count_, "", 1).run(doc);
  ParsedFiles::instance().store(name, bytes, root, node_count_ - nodes_before);
  return finish_file(std::move(root), name, id);
}

Value Loader::finish_file(Value root, const std::string& name, const std::string& id) {
  const std::vector<Include> includes = take_includes(root, name);
  std::vector<Entry> own_overrides;
  take_overrides(root, own_overrides);
  if (!includes.empty()) {
    // Files included side by side own their top-level keys: none may define another's.
    Value included;
    included.kind = Value::Kind::mapping;
    std::unordered_map<std::string, std::size_t> index;
    for (const Include& inc : includes) {
      Value sub = load_file(inc.name, inc.mark, inc.path);
      for (Entry& e : sub.entries) {
        const auto [pos, inserted] = index.emplace(e.key, included.entries.size());
        if (!inserted)
          throw ConfigError(
              e.key_mark, e.key,
              "top-level key defined twice (first at " + to_string(included.entries[pos->second].key_mark) + ")");
        included.entries.push_back(std::move(e));
      }
    }
    // This file's own keys first, merged with what it includes; then the included keys it leaves.
    for (Entry& e : root.entries) {
      const auto it = index.find(e.key);
      if (it == index.end()) continue;
      Entry& inc = included.entries[it->second];
      merge_included(inc, e, shown_text(e.key), true);
      e.value = std::move(inc.value);
      index.erase(it);
    }
    for (std::size_t i = 0; i < included.entries.size(); ++i)
      if (index.count(included.entries[i].key) != 0) root.entries.push_back(std::move(included.entries[i]));
  }
  for (Entry& o : own_overrides) file_overrides_.push_back(std::move(o));
  open_files_.pop_back();
  done_files_.emplace(id, name);
  return root;
}

void Loader::take_overrides(Value& root, std::vector<Entry>& into) const {
  const auto it = std::find_if(root.entries.begin(), root.entries.end(),
                               [](const Entry& e) { return e.key == "overrides"; });
  if (it == root.entries.end()) return;
  Value value = std::move(it->value);
  root.entries.erase(it);
  if (value.kind != Value::Kind::mapping)
    fail_value(value, "overrides", "a mapping of key paths to values (aero.derivatives.Cm_q: {scale: 0.7})",
               describe(value));
  for (Entry& e : value.entries) into.push_back(std::move(e));
}

std::vector<Include> Loader::take_includes(Value& root, const std::string& file) const {
  const auto it = std::find_if(root.entries.begin(), root.entries.end(),
                               [](const Entry& e) { return e.key == "include"; });
  if (it == root.entries.end()) return {};
  const Value value = std::move(it->value);
  root.entries.erase(it);

  const fs::path base = fs::path(file).parent_path();
  const auto resolve = [&](const Value& v, const std::string& path) {
    if (v.kind != Value::Kind::scalar || v.text.empty()) fail_value(v, path, "a file name", describe(v));
    if (v.text.size() > kMaxFileName)
      fail_value(v, path, "a file name of at most " + std::to_string(kMaxFileName) + " bytes",
                 quote(v.text) + " (" + std::to_string(v.text.size()) + " bytes)");
    return Include{(base / v.text).lexically_normal().string(), v.mark, path};
  };
  std::vector<Include> out;
  if (value.kind == Value::Kind::scalar) {
    out.push_back(resolve(value, "include"));
  } else if (value.kind == Value::Kind::sequence) {
    for (std::size_t i = 0; i < value.items.size(); ++i)
      out.push_back(resolve(value.items[i], "include[" + std::to_string(i) + "]"));
  } else {
    fail_value(value, "include", "a file name or a sequence of file names", describe(value));
  }
  return out;
}

std::vector<Step> parse_key_path(const std::string& key_path, const Mark& at, bool set_text) {
  const auto bad = [&]() {
    throw ConfigError(
        at, "",
        std::string(set_text ? "expected key.path=value" : "expected a key path") +
            " (keys joined by '.', sequence indices like cases[2]), found the key path " + quote(key_path));
  };
  std::vector<Step> steps;
  const std::size_t n = key_path.size();
  std::size_t i = 0;
  while (true) {
    const std::size_t start = i;
    while (i < n && key_path[i] != '.' && key_path[i] != '[' && key_path[i] != ']') ++i;
    if (i == start) bad();
    steps.push_back(Step{key_path.substr(start, i - start), 0, false});
    while (i < n && key_path[i] == '[') {
      const std::size_t digits = ++i;
      while (i < n && is_digit(key_path[i])) ++i;
      if (i == digits || i == n || key_path[i] != ']') bad();
      Step step;
      step.is_index = true;
      const auto [end, ec] = std::from_chars(key_path.data() + digits, key_path.data() + i, step.index);
      if (ec != std::errc() || end != key_path.data() + i) bad();
      steps.push_back(step);
      ++i;
    }
    if (i == n) break;
    if (key_path[i] != '.') bad();
    ++i;
  }
  return steps;
}

// Whether a concrete key path (`imus.fog_analog.gyro.clock`, `cases[3].x`) matches a pattern of
// the same shape where `*` stands for one key and `[*]` for one index.
bool key_path_matches(const std::string& pattern, const std::string& path) {
  std::size_t i = 0, j = 0;
  while (i < pattern.size() && j < path.size()) {
    if (pattern.compare(i, 3, "[*]") == 0 && path[j] == '[') {
      const std::size_t close = path.find(']', j);
      if (close == std::string::npos) return false;
      i += 3; j = close + 1;
    } else if (pattern[i] == '*') {
      while (j < path.size() && path[j] != '.' && path[j] != '[') ++j;
      ++i;
    } else if (pattern[i] == path[j]) {
      ++i; ++j;
    } else {
      return false;
    }
  }
  return i == pattern.size() && j == path.size();
}

bool matches_any(const std::vector<std::string>& patterns, const std::string& key_path) {
  return std::any_of(patterns.begin(), patterns.end(),
                     [&](const std::string& p) { return key_path_matches(p, key_path); });
}

Value& step_into_path(Value& parent, const Step& step, std::string& shown, const Mark& at,
                      const std::vector<std::string>& optional) {
  const auto optional_mapping = [&](const std::string& key_path) { return matches_any(optional, key_path); };
  const std::string parent_name = shown.empty() ? "the root" : shown;
  if (!step.is_index) {
    shown = join_key(shown, step.key);
    if (parent.kind != Value::Kind::mapping)
      throw ConfigError(at, shown,
                        "unknown key path: expected " + parent_name + " to be a mapping, found " + describe(parent));
    std::vector<std::string> keys;  // for the message; a few are enough to spot a typo
    for (Entry& e : parent.entries) {
      if (e.key == step.key) return e.value;
      if (keys.size() < 20) keys.push_back(shown_text(e.key));
      else if (keys.size() == 20) keys.push_back("...");
    }
    if (optional_mapping(shown)) {
      // An optional mapping the files leave out: the override creates it, located at the --set.
      Entry e;
      e.key = step.key;
      e.key_mark = at;
      e.value.kind = Value::Kind::mapping;
      e.value.mark = at;
      parent.entries.push_back(std::move(e));
      return parent.entries.back().value;
    }
    throw ConfigError(at, shown,
                      "unknown key path: expected a key of " + parent_name + " (one of: " + join_list(keys) +
                          "), found " + quote(step.key));
  }
  shown += "[" + std::to_string(step.index) + "]";
  if (parent.kind != Value::Kind::sequence)
    throw ConfigError(at, shown,
                      "unknown key path: expected " + parent_name + " to be a sequence, found " + describe(parent));
  if (step.index >= parent.items.size())
    throw ConfigError(at, shown,
                      "unknown key path: expected an index below " + std::to_string(parent.items.size()) + " (" +
                          parent_name + " has " + count_items(parent.items.size(), "element", "elements") +
                          "), found " + std::to_string(step.index));
  return parent.items[step.index];
}

void Loader::apply_override(Value& root, const std::string& text) {
  out_.digest_material += "set " + std::to_string(text.size()) + ":" + text + "\n";
  const Source source{"--set " + shown_text(text), true};
  const Mark at{source.name, 0, 0};
  if (const std::size_t bad = io::utf8_error_at(text); bad != std::string::npos)
    throw ConfigError(at, "",
                      "expected an override in UTF-8, found " + quote(text) + " (not UTF-8 from byte " +
                          std::to_string(bad + 1) + " on)");
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) throw ConfigError(at, "", "expected key.path=value, found no '='");
  const std::vector<Step> steps = parse_key_path(text.substr(0, eq), at, true);

  // Walk to the parent first: a missing parent is an error even if the value is bad too.
  Value* parent = &root;
  std::string shown;
  for (std::size_t i = 0; i + 1 < steps.size(); ++i) parent = &step_into(*parent, steps[i], shown, at);
  const Step& leaf = steps.back();
  const std::string leaf_path =
      leaf.is_index ? shown + "[" + std::to_string(leaf.index) + "]" : join_key(shown, leaf.key);
  if (!leaf.is_index && parent->kind != Value::Kind::mapping)
    throw ConfigError(at, leaf_path,
                      "unknown key path: expected " + (shown.empty() ? std::string("the root") : shown) +
                          " to be a mapping, found " + describe(*parent));

  const std::string value_text = text.substr(eq + 1);
  Value value;
  if (is_decimal_number(value_text)) {
    // A plain decimal number is the plain scalar the parser would give (Converter::convert), made
    // without it: montecarlo applies one such override per dispersed key to every sample.
    if (++node_count_ > kMaxNodes) throw ConfigError(at, leaf_path, too_many_nodes());
    if (static_cast<int>(steps.size()) + 1 > kMaxDepth) throw ConfigError(at, leaf_path, too_deep(""));
    value.kind = Value::Kind::scalar;
    value.mark = at;
    value.text = value_text;
  } else {
    check_open_brackets(value_text, source, leaf_path);
    const YAML::Node y = parse_document(value_text, source, leaf_path);
    check_single_document(value_text, source, leaf_path);
    if ((y.IsSequence() || y.IsMap()) && y.Style() == YAML::EmitterStyle::Block)
      throw ConfigError(
          at, leaf_path,
          std::string("expected a scalar or a flow value such as [1, 2] or {a: 1}, found a block ") +
              (y.IsMap() ? "mapping" : "sequence"));
    value = Converter(source, node_count_, leaf_path, static_cast<int>(steps.size()) + 1).run(y);
  }

  // The copies of a subtree holding the key take the same edit (a derived variant of the variant
  // set), but for what they, or an earlier explicit edit, say themselves.
  const Value edit = copies_.empty() ? Value{} : value;
  if (is_relative(value)) {
    Value* target = leaf.is_index ? nullptr : const_cast<Value*>(parent->find(leaf.key));
    if (leaf.is_index) {
      std::string ignored = shown;
      target = &step_into(*parent, leaf, ignored, at);
    }
    if (target == nullptr)
      throw ConfigError(at, leaf_path, "expected a key that exists for a relative change, found none");
    apply_relative(*target, value, leaf_path, at);
  } else if (leaf.is_index) {
    std::string ignored = shown;
    step_into(*parent, leaf, ignored, at) = std::move(value);
  } else {
    Value* existing = nullptr;
    for (Entry& e : parent->entries)
      if (e.key == leaf.key) existing = &e.value;
    if (existing != nullptr) *existing = std::move(value);
    else parent->entries.push_back(Entry{leaf.key, at, std::move(value)});
  }
  if (!copies_.empty()) Editor(optional_, new_keys_, node_count_).propagate(root, copies_, leaf_path, edit, kept_, at);
  kept_.push_back(leaf_path);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string to_string(const Mark& mark) {
  // A file name as given, unless it holds a control character (a newline would forge a message
  // line) or is not UTF-8: then quoted with those escaped, whole (a path is worth its length).
  const bool plain = io::valid_utf8(mark.file) && std::none_of(mark.file.begin(), mark.file.end(), [](char c) {
                       const auto u = static_cast<unsigned char>(c);
                       return u < 0x20 || u == 0x7F;
                     });
  const std::string file = plain ? mark.file : quote_whole(mark.file);
  if (mark.line == 0) return file;
  return file + ":" + std::to_string(mark.line) + ":" + std::to_string(mark.column);
}

ConfigError::ConfigError(Mark mark, std::string key_path, const std::string& detail)
    : std::runtime_error(compose(mark, key_path, detail)),
      mark_(std::move(mark)),
      key_path_(std::move(key_path)) {}

Bounds Bounds::any() { return Bounds{}; }
Bounds Bounds::positive() { return greater_than(0.0); }
Bounds Bounds::nonnegative() { return at_least(0.0); }
Bounds Bounds::closed(double lo, double hi) { return make_bounds(lo, hi, false, false); }
Bounds Bounds::open(double lo, double hi) { return make_bounds(lo, hi, true, true); }
Bounds Bounds::open_closed(double lo, double hi) { return make_bounds(lo, hi, true, false); }
Bounds Bounds::closed_open(double lo, double hi) { return make_bounds(lo, hi, false, true); }
Bounds Bounds::at_least(double lo) { return make_bounds(lo, Bounds{}.hi, false, true); }
Bounds Bounds::greater_than(double lo) { return make_bounds(lo, Bounds{}.hi, true, true); }
Bounds Bounds::at_most(double hi) { return make_bounds(Bounds{}.lo, hi, true, false); }
Bounds Bounds::less_than(double hi) { return make_bounds(Bounds{}.lo, hi, true, true); }

bool Bounds::contains(double x) const {
  if (!std::isfinite(x)) return false;
  const bool above_lo = lo_open ? x > lo : x >= lo;
  const bool below_hi = hi_open ? x < hi : x <= hi;
  return above_lo && below_hi;
}

std::string Bounds::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (!has_lo && !has_hi) return "";
  if (!has_hi) return (lo_open ? "> " : ">= ") + format_number(lo);
  if (!has_lo) return (hi_open ? "< " : "<= ") + format_number(hi);
  return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
         (hi_open ? ")" : "]");
}

const Value* Value::find(const std::string& key) const {
  for (const Entry& e : entries)
    if (e.key == key) return &e.value;
  return nullptr;
}

Loaded load(const std::string& path, const std::vector<std::string>& overrides,
            const std::vector<std::string>& optional_mappings) {
  Schema schema;
  schema.optional_mappings = optional_mappings;
  return load(path, overrides, schema);
}

namespace {

/// The last tree each (root file, schema) gave before its --set texts, with what it read. A load
/// whose files still hold the same bytes (read again and compared: the digest's material is
/// those bytes) starts from a copy of it instead of merging the includes, resolving the derived
/// variants and applying the files' overrides again: montecarlo loads the same files once per
/// sample with other --set texts. The schema is told apart by its content and its resolve step's
/// type. Thread-safe.
class PreSetTrees {
 public:
  struct Tree {
    Value root;
    std::string digest_material;
    std::vector<std::string> files;
    std::vector<AppliedOverride> overrides;
    std::size_t nodes = 0;
    std::vector<CopiedSubtree> copies;
    std::vector<std::string> kept;
  };
  static PreSetTrees& instance() {
    static PreSetTrees t;
    return t;
  }
  static std::string key(const std::string& path, const Schema& schema) {
    std::string k = path + '\0' + schema.sequence_root_key + '\0' +
                    (schema.resolve ? schema.resolve.target_type().name() : "") + '\0';
    for (const auto& m : schema.optional_mappings) k += m + '\1';
    k += '\0';
    for (const auto& m : schema.new_keys) k += m + '\1';
    return k;
  }
  /// Shared, so that a load copies the tree outside the lock (two threads' samples at once).
  std::shared_ptr<const Tree> find(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = trees_.find(key);
    return it == trees_.end() ? nullptr : it->second;
  }
  void store(const std::string& key, Tree t) {
    auto shared = std::make_shared<const Tree>(std::move(t));
    std::lock_guard<std::mutex> lock(mutex_);
    if (trees_.size() >= 16) trees_.clear();
    trees_[key] = std::move(shared);
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const Tree>> trees_;
};

/// Whether one key path is the other or lies inside it ("imus.a" and "imus.a.gyro", "cases" and
/// "cases[2].id"): an edit of either reaches the other's subtree.
bool nested(const std::string& a, const std::string& b) {
  const std::string& shorter = a.size() < b.size() ? a : b;
  const std::string& longer = a.size() < b.size() ? b : a;
  if (longer.compare(0, shorter.size(), shorter) != 0) return false;
  return longer.size() == shorter.size() || longer[shorter.size()] == '.' || longer[shorter.size()] == '[';
}

/// The cached tree's root as a load's caller will read it: each subtree of `unread` that no
/// override (the --set texts' key paths), no copy of the resolve step and no earlier edit reaches
/// is left empty, its kind and place kept (a mapping the caller skips unread is still there).
Value copy_for_reading(const Value& root, const std::vector<Unread>& unread, const std::vector<std::string>& overrides,
                       const std::vector<CopiedSubtree>& copies, const std::vector<std::string>& kept) {
  if (unread.empty() || root.kind != Value::Kind::mapping) return root;
  auto reached = [&](const std::string& path) {
    for (const std::string& text : overrides)
      if (nested(path, text.substr(0, text.find('=')))) return true;
    for (const CopiedSubtree& c : copies)
      if (nested(path, c.from) || nested(path, c.to)) return true;
    for (const std::string& k : kept)
      if (nested(path, k)) return true;
    return false;
  };
  auto hollow = [](const Value& v) {
    Value h;
    h.kind = v.kind;
    h.mark = v.mark;
    return h;
  };
  Value out;
  out.kind = root.kind;
  out.mark = root.mark;
  out.entries.reserve(root.entries.size());
  for (const Entry& e : root.entries) {
    const Unread* u = nullptr;
    for (const Unread& x : unread)
      if (x.key == e.key) u = &x;
    // Whole: not named, reached, or not the mapping `except` expects (its reader's message then
    // shows what is there).
    if (u == nullptr || (u->except.empty() ? reached(e.key) : e.value.kind != Value::Kind::mapping)) {
      out.entries.push_back(e);
    } else if (u->except.empty()) {
      out.entries.push_back(Entry{e.key, e.key_mark, hollow(e.value)});
    } else {
      // Children of a mapping: only those the caller reads whole.
      Entry copy{e.key, e.key_mark, hollow(e.value)};
      for (const Entry& c : e.value.entries) {
        const bool read = std::find(u->except.begin(), u->except.end(), c.key) != u->except.end();
        if (read || reached(e.key + "." + c.key)) copy.value.entries.push_back(c);
        else copy.value.entries.push_back(Entry{c.key, c.key_mark, hollow(c.value)});
      }
      out.entries.push_back(std::move(copy));
    }
  }
  return out;
}

}  // namespace

Loaded load(const std::string& path, const std::vector<std::string>& overrides, const Schema& schema) {
  return load(path, overrides, schema, Reuse::checked);
}

Loaded load(const std::string& path, const std::vector<std::string>& overrides, const Schema& schema, Reuse reuse,
            const std::vector<Unread>& unread) {
  // The file names of messages and of the manifest's "config" are the path as given.
  if (const std::size_t bad = io::utf8_error_at(path); bad != std::string::npos)
    throw ConfigError(Mark{quote(path), 0, 0}, "",
                      "expected a config file path in UTF-8 (it is recorded in JSON), found a path that is "
                      "not UTF-8 from byte " + std::to_string(bad + 1) + " on");
  Loaded out;
  Loader loader(out, schema.optional_mappings, schema.new_keys);
  loader.set_sequence_root_key(schema.sequence_root_key);
  const std::string cache_key = PreSetTrees::key(path, schema);
  Value root;
  std::shared_ptr<const PreSetTrees::Tree> tree = PreSetTrees::instance().find(cache_key);
  if (tree && reuse == Reuse::checked) {
    // A file gone or changed since: loaded afresh, so that its error names the including place.
    std::string material;
    try {
      for (const std::string& name : tree->files) {
        const std::string bytes = read_bytes(name, Mark{name, 0, 0}, "");
        material += "file " + std::to_string(name.size()) + ":" + name + " " + std::to_string(bytes.size()) + ":" +
                    bytes + "\n";
      }
    } catch (const ConfigError&) {
      material.clear();
    }
    if (material != tree->digest_material) tree.reset();
  }
  if (tree) {
    root = copy_for_reading(tree->root, unread, overrides, tree->copies, tree->kept);
    out.digest_material = tree->digest_material;
    out.files = tree->files;
    out.overrides = tree->overrides;
    loader.node_count() = tree->nodes;
    loader.copies() = tree->copies;
    loader.kept() = tree->kept;
  } else {
    root = loader.load_file(path, Mark{path, 0, 0}, "");
    const Editor edit(schema.optional_mappings, schema.new_keys, loader.node_count());
    if (schema.resolve) schema.resolve(root, edit, loader.copies());
    for (const Entry& o : loader.file_overrides()) {
      edit.assign(root, "", o.key, o.value, o.key_mark);
      edit.propagate(root, loader.copies(), o.key, o.value, loader.kept(), o.key_mark);
      loader.kept().push_back(o.key);
      out.overrides.push_back(AppliedOverride{o.key, emit_yaml(o.value, true), to_string(o.key_mark)});
    }
    PreSetTrees::instance().store(cache_key, PreSetTrees::Tree{root, out.digest_material, out.files, out.overrides,
                                                               loader.node_count(), loader.copies(), loader.kept()});
  }
  for (const std::string& text : overrides) {
    loader.apply_override(root, text);
    out.sets.push_back(text);
  }
  out.root = std::make_shared<const Value>(std::move(root));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Editor

void Editor::charge(const Value& v, const Mark& at, const std::string& path) const {
  // Iterative: the tree is at most 64 deep, but a count need not recurse at all.
  std::vector<const Value*> todo = {&v};
  while (!todo.empty()) {
    const Value* n = todo.back();
    todo.pop_back();
    if (++node_count_ > kMaxNodes) throw ConfigError(at, path, too_many_nodes());
    for (const Value& item : n->items) todo.push_back(&item);
    for (const Entry& e : n->entries) todo.push_back(&e.value);
  }
}

bool Editor::optional_mapping(const std::string& key_path) const { return matches_any(optional_, key_path); }

void Editor::assign(Value& base, const std::string& base_path, const std::string& key_path, const Value& value,
                    const Mark& at) const {
  const std::vector<Step> steps = parse_key_path(key_path, at, false);
  Value* parent = &base;
  std::string shown = base_path;
  for (std::size_t i = 0; i + 1 < steps.size(); ++i) parent = &step_into_path(*parent, steps[i], shown, at, optional_);
  const Step& leaf = steps.back();
  const std::string parent_path = shown;
  Value* target = nullptr;
  if (!leaf.is_index && parent->kind == Value::Kind::mapping) {
    for (Entry& e : parent->entries)
      if (e.key == leaf.key) target = &e.value;
    const std::string leaf_path = join_key(parent_path, leaf.key);
    if (target == nullptr && !is_relative(value) &&
        (matches_any(new_keys_, leaf_path) || matches_any(optional_, parent_path))) {
      parent->entries.push_back(Entry{leaf.key, at, Value{}});
      target = &parent->entries.back().value;
    }
  }
  // The existing leaf, or the reason there is none (step_into_path's message, or an optional
  // mapping it creates).
  if (target == nullptr) target = &step_into_path(*parent, leaf, shown, at, optional_);
  const std::string leaf_path =
      leaf.is_index ? parent_path + "[" + std::to_string(leaf.index) + "]" : join_key(parent_path, leaf.key);
  if (is_relative(value)) {
    apply_relative(*target, value, leaf_path, at);
    return;
  }
  charge(value, at, leaf_path);
  *target = value;
}

namespace {

/// Whether key paths a and b name one node, or one lies inside the other (on a step's boundary:
/// gyro.stages holds gyro.stages[1], not gyro.stages_x).
bool nested_paths(const std::string& a, const std::string& b) {
  const std::string& s = a.size() <= b.size() ? a : b;
  const std::string& l = a.size() <= b.size() ? b : a;
  return l.compare(0, s.size(), s) == 0 && (l.size() == s.size() || l[s.size()] == '.' || l[s.size()] == '[');
}

/// Whether the tree has a node at key_path (nothing is created).
bool has_path(const Value& root, const std::string& key_path, const Mark& at) {
  const Value* v = &root;
  for (const Step& step : parse_key_path(key_path, at, false)) {
    if (step.is_index) {
      if (v->kind != Value::Kind::sequence || step.index >= v->items.size()) return false;
      v = &v->items[step.index];
    } else {
      v = v->kind == Value::Kind::mapping ? v->find(step.key) : nullptr;
      if (v == nullptr) return false;
    }
  }
  return true;
}

}  // namespace

void Editor::propagate(Value& root, const std::vector<CopiedSubtree>& copies, const std::string& key_path,
                       const Value& value, const std::vector<std::string>& kept, const Mark& at) const {
  for (const CopiedSubtree& c : copies) {
    // Only a key below the copied subtree: replacing the whole base is not an edit of its copies.
    if (key_path.size() <= c.from.size() + 1 || key_path.compare(0, c.from.size(), c.from) != 0 ||
        key_path[c.from.size()] != '.')
      continue;
    const std::string rel = key_path.substr(c.from.size() + 1), target = c.to + "." + rel;
    if (std::any_of(c.edits.begin(), c.edits.end(), [&](const std::string& e) { return nested_paths(e, rel); }) ||
        std::any_of(kept.begin(), kept.end(), [&](const std::string& k) { return nested_paths(k, target); }))
      continue;
    // A key the base did not have (a misspelt one, which the loading reports there) is not copied.
    if (!has_path(root, target, at) && !matches_any(new_keys_, target)) continue;
    assign(root, "", target, value, at);
    propagate(root, copies, target, value, kept, at);  // the copies' own copies (acyclic: variants.cpp)
  }
}

// ---------------------------------------------------------------------------------------------
// Reading and writing nodes outside a Map

std::string describe_value(const Value& v) { return describe(v); }

namespace {

// A scalar that reads back as itself when written without quotes, in block and in flow context:
// numbers and booleans always (their meaning is their plain form), other text only when it holds
// nothing YAML gives a meaning to. Anything else is double-quoted, which a string reader accepts.
bool plain_safe(const std::string& t) {
  if (is_decimal_number(t) || t == "true" || t == "false") return true;
  if (t.empty() || t.size() > 200) return false;
  if (std::string_view("-?:,[]{}#&*!|>'\"%@` ").find(t.front()) != std::string_view::npos) return false;
  if (t.back() == ' ' || t.back() == ':') return false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto u = static_cast<unsigned char>(t[i]);
    if (u < 0x20 || u == 0x7F || t[i] == ',' || t[i] == '[' || t[i] == ']' || t[i] == '{' || t[i] == '}') return false;
    if (t[i] == ':' && i + 1 < t.size() && t[i + 1] == ' ') return false;
    if (t[i] == '#' && t[i - 1] == ' ') return false;
  }
  // Words YAML reads as null or (1.1) booleans: a quoted copy means the same text to our reader.
  static const std::unordered_set<std::string> special = {"~", "null", "Null", "NULL", "y", "Y", "yes", "Yes", "YES",
                                                          "n", "N", "no", "No", "NO", "on", "On", "ON", "off",
                                                          "Off", "OFF", "True", "TRUE", "False", "FALSE"};
  return special.count(t) == 0;
}

std::string double_quoted(const std::string& t) {
  std::string out = "\"";
  for (const char c : t) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') out += "\\\"";
    else if (c == '\\') out += "\\\\";
    else if (c == '\n') out += "\\n";
    else if (c == '\t') out += "\\t";
    else if (u < 0x20 || u == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string scalar_text(const Value& v) {
  if (v.kind == Value::Kind::null) return "~";
  return !v.quoted && plain_safe(v.text) ? v.text : double_quoted(v.text);
}

std::string key_text(const std::string& k) { return plain_safe(k) && !is_decimal_number(k) ? k : double_quoted(k); }

bool has_mapping(const Value& v) {
  if (v.kind == Value::Kind::mapping) return true;
  return std::any_of(v.items.begin(), v.items.end(), has_mapping);
}

std::string flow_text(const Value& v) {
  switch (v.kind) {
    case Value::Kind::null:
    case Value::Kind::scalar:
      return scalar_text(v);
    case Value::Kind::sequence: {
      std::string out = "[";
      for (std::size_t i = 0; i < v.items.size(); ++i) out += (i ? ", " : "") + flow_text(v.items[i]);
      return out + "]";
    }
    case Value::Kind::mapping: {
      std::string out = "{";
      for (std::size_t i = 0; i < v.entries.size(); ++i)
        out += (i ? ", " : "") + key_text(v.entries[i].key) + ": " + flow_text(v.entries[i].value);
      return out + "}";
    }
  }
  return "~";
}

void emit_block(const Value& v, int indent, std::string& out);

// A mapping's entries, the first after `first` (a sequence item's "- ") when given.
void emit_entries(const Value& v, int indent, const std::string& first, std::string& out) {
  for (std::size_t i = 0; i < v.entries.size(); ++i) {
    const Entry& e = v.entries[i];
    out += i == 0 && !first.empty() ? first : std::string(static_cast<std::size_t>(indent), ' ');
    out += key_text(e.key) + ":";
    const Value& x = e.value;
    const bool block = (x.kind == Value::Kind::mapping && !x.entries.empty()) ||
                       (x.kind == Value::Kind::sequence && has_mapping(x));
    if (block) {
      out += "\n";
      emit_block(x, indent + 2, out);
    } else {
      out += " " + flow_text(x) + "\n";
    }
  }
}

void emit_block(const Value& v, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (v.kind == Value::Kind::mapping) {
    if (v.entries.empty()) out += pad + "{}\n";
    emit_entries(v, indent, "", out);
    return;
  }
  if (v.kind != Value::Kind::sequence || !has_mapping(v)) {
    out += pad + flow_text(v) + "\n";
    return;
  }
  for (const Value& item : v.items) {
    if (item.kind == Value::Kind::mapping && !item.entries.empty()) {
      emit_entries(item, indent + 2, pad + "- ", out);
    } else if (item.kind == Value::Kind::sequence && has_mapping(item)) {
      out += pad + "-\n";
      emit_block(item, indent + 2, out);
    } else {
      out += pad + "- " + flow_text(item) + "\n";
    }
  }
}

}  // namespace

std::string emit_yaml(const Value& v, bool flow) {
  if (flow) return flow_text(v);
  std::string out;
  emit_block(v, 0, out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Map

// Keys asked for, per mapping node. Keyed by node so that every view of one mapping agrees.
struct Map::State {
  struct Asked {
    std::vector<std::string> order;  // for the "expected one of" list
    std::unordered_set<std::string> set;
  };
  std::unordered_map<const Value*, Asked> asked;
};

Map::Map(std::shared_ptr<const Value> node, std::shared_ptr<State> state, std::string path)
    : node_(std::move(node)), state_(std::move(state)), path_(std::move(path)) {}

Map root(const Loaded& loaded) {
  if (!loaded.root || loaded.root->kind != Value::Kind::mapping)
    throw std::logic_error("yamlcfg::root: Loaded holds no root mapping (not produced by load())");
  return Map(loaded.root, std::make_shared<Map::State>(), "");
}

std::string Map::key_path(const std::string& key) const { return join_key(path_, key); }

const Value* Map::lookup(const std::string& key) {
  State::Asked& asked = state_->asked[node_.get()];
  if (asked.set.insert(key).second) asked.order.push_back(key);
  return node_->find(key);
}

const Value& Map::require(const std::string& key, const std::string& expected) {
  const Value* v = lookup(key);
  if (v == nullptr)
    throw ConfigError(node_->mark, key_path(key), "missing required key (expected " + expected + ")");
  return *v;
}

Map Map::child(const Value& node, std::string path) const {
  // Aliasing constructor: points at the child while owning the whole tree.
  return Map(std::shared_ptr<const Value>(node_, &node), state_, std::move(path));
}

double Map::num(const std::string& key, Bounds b) {
  return read_number(require(key, number_expectation(b)), key_path(key), b);
}

double Map::num(const std::string& key, double def, Bounds b) {
  const Value* v = lookup(key);
  return v ? read_number(*v, key_path(key), b) : def;
}

std::int64_t Map::integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
  return read_integer(require(key, integer_expectation(lo, hi)), key_path(key), lo, hi);
}

std::int64_t Map::integer(const std::string& key, std::int64_t def, std::int64_t lo, std::int64_t hi) {
  const Value* v = lookup(key);
  return v ? read_integer(*v, key_path(key), lo, hi) : def;
}

bool Map::boolean(const std::string& key) {
  return read_boolean(require(key, "true or false"), key_path(key));
}

bool Map::boolean(const std::string& key, bool def) {
  const Value* v = lookup(key);
  return v ? read_boolean(*v, key_path(key)) : def;
}

std::string Map::str(const std::string& key) { return read_string(require(key, "a string"), key_path(key)); }

std::string Map::str(const std::string& key, const std::string& def) {
  const Value* v = lookup(key);
  return v ? read_string(*v, key_path(key)) : def;
}

std::string Map::choice(const std::string& key, const std::vector<std::string>& allowed) {
  return read_choice(require(key, choice_expectation(allowed)), key_path(key), allowed);
}

std::string Map::choice(const std::string& key, const std::string& def,
                        const std::vector<std::string>& allowed) {
  const Value* v = lookup(key);
  return v ? read_choice(*v, key_path(key), allowed) : def;
}

Eigen::Vector3d Map::vec3(const std::string& key, Bounds b) {
  return read_vec3(require(key, vec3_expectation(b)), key_path(key), b);
}

Eigen::Vector3d Map::vec3(const std::string& key, const Eigen::Vector3d& def, Bounds b) {
  const Value* v = lookup(key);
  return v ? read_vec3(*v, key_path(key), b) : def;
}

Eigen::MatrixXd Map::matrix(const std::string& key, int rows, int cols, Bounds b) {
  if (rows == 0 || rows < -1 || cols == 0 || cols < -1)
    throw std::invalid_argument("yamlcfg::Map::matrix: rows and cols must be >= 1 or -1 (any)");
  const std::string range = b.describe();
  const std::string each = range.empty() ? "" : ", each " + range;
  const std::string row_text =
      cols > 0 ? "rows of " + count_items(static_cast<std::size_t>(cols), "number", "numbers")
               : "equal-length rows of numbers";
  const std::string expected =
      (rows > 0 && cols > 0 ? "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix ("
                            : "a matrix (") +
      (rows > 0 ? std::to_string(rows) + " " : "a sequence of ") + row_text + each + ")";

  const std::string path = key_path(key);
  const Value& v = require(key, expected);
  if (v.kind != Value::Kind::sequence) fail_value(v, path, expected, describe(v));
  if (v.items.empty() || (rows > 0 && v.items.size() != static_cast<std::size_t>(rows)))
    fail_value(v, path, expected, describe_length(v));

  const std::size_t n_rows = v.items.size();
  std::size_t n_cols = cols > 0 ? static_cast<std::size_t>(cols) : 0;  // 0: taken from row 0
  Eigen::MatrixXd out;
  for (std::size_t r = 0; r < n_rows; ++r) {
    const Value& row = v.items[r];
    const std::string row_path = path + "[" + std::to_string(r) + "]";
    if (row.kind != Value::Kind::sequence || row.items.empty()) {
      const std::string row_expected =
          n_cols > 0 ? "a row of " + count_items(n_cols, "number", "numbers") : "a row of numbers";
      fail_value(row, row_path, row_expected, describe_length(row));
    }
    if (n_cols == 0) n_cols = row.items.size();
    if (row.items.size() != n_cols)
      fail_value(row, row_path,
                 "a row of " + count_items(n_cols, "number", "numbers") + (cols > 0 ? "" : " (as row 0)"),
                 describe_length(row));
    if (r == 0) out.resize(static_cast<Eigen::Index>(n_rows), static_cast<Eigen::Index>(n_cols));
    for (std::size_t c = 0; c < n_cols; ++c)
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          read_number(row.items[c], row_path + "[" + std::to_string(c) + "]", b);
  }
  return out;
}

std::vector<double> Map::num_list(const std::string& key, std::size_t min_len, std::size_t max_len,
                                  Bounds b) {
  if (min_len > max_len) throw std::invalid_argument("yamlcfg::Map::num_list: min_len > max_len");
  std::string expected = "a sequence of ";
  if (min_len == max_len)
    expected += count_items(min_len, "number", "numbers");
  else if (max_len == std::numeric_limits<std::size_t>::max())
    expected += min_len == 0 ? "numbers" : "at least " + count_items(min_len, "number", "numbers");
  else
    expected += std::to_string(min_len) + " to " + std::to_string(max_len) + " numbers";
  const std::string range = b.describe();
  if (!range.empty()) expected += " " + range;

  const std::string path = key_path(key);
  const Value& v = require(key, expected);
  if (v.kind != Value::Kind::sequence) fail_value(v, path, expected, describe(v));
  if (v.items.size() < min_len || v.items.size() > max_len) fail_value(v, path, expected, describe_length(v));
  std::vector<double> out;
  out.reserve(v.items.size());
  for (std::size_t i = 0; i < v.items.size(); ++i)
    out.push_back(read_number(v.items[i], path + "[" + std::to_string(i) + "]", b));
  return out;
}

std::vector<std::string> Map::str_list(const std::string& key) {
  const std::string path = key_path(key);
  const Value& v = require(key, "a sequence of strings");
  if (v.kind != Value::Kind::sequence) fail_value(v, path, "a sequence of strings", describe(v));
  std::vector<std::string> out;
  out.reserve(v.items.size());
  for (std::size_t i = 0; i < v.items.size(); ++i)
    out.push_back(read_string(v.items[i], path + "[" + std::to_string(i) + "]"));
  return out;
}

bool Map::has(const std::string& key) const { return node_->find(key) != nullptr; }

Map Map::map(const std::string& key) {
  const std::string path = key_path(key);
  const Value& v = require(key, "a mapping");
  if (v.kind != Value::Kind::mapping) fail_value(v, path, "a mapping", describe(v));
  return child(v, path);
}

std::vector<Map> Map::map_list(const std::string& key) {
  const std::string path = key_path(key);
  const Value& v = require(key, "a sequence of mappings");
  if (v.kind != Value::Kind::sequence) fail_value(v, path, "a sequence of mappings", describe(v));
  std::vector<Map> out;
  out.reserve(v.items.size());
  for (std::size_t i = 0; i < v.items.size(); ++i) {
    const Value& item = v.items[i];
    const std::string item_path = path + "[" + std::to_string(i) + "]";
    if (item.kind != Value::Kind::mapping) fail_value(item, item_path, "a mapping", describe(item));
    out.push_back(child(item, item_path));
  }
  return out;
}

std::vector<std::string> Map::keys() const {
  std::vector<std::string> out;
  out.reserve(node_->entries.size());
  for (const Entry& e : node_->entries) out.push_back(e.key);
  return out;
}

void Map::consume(const std::string& key) { lookup(key); }

void Map::fail(const std::string& key, const std::string& expected, const std::string& found) const {
  throw ConfigError(mark(key), key_path(key), "expected " + expected + ", found " + found);
}

void Map::fail_key(const std::string& key, const std::string& expected, const std::string& found) const {
  for (const Entry& e : node_->entries)
    if (e.key == key) throw ConfigError(e.key_mark, key_path(key), "expected " + expected + ", found " + found);
  fail(key, expected, found);
}

void Map::fail_here(const std::string& message) const { throw ConfigError(mark(), path_, message); }

Mark Map::mark() const { return node_->mark; }

Mark Map::mark(const std::string& key) const {
  const Value* v = node_->find(key);
  return v ? v->mark : node_->mark;
}

void Map::done() const {
  const auto it = state_->asked.find(node_.get());
  done(it == state_->asked.end() ? std::vector<std::string>{} : it->second.order);
}

void Map::done(const std::vector<std::string>& accepted) const {
  const auto it = state_->asked.find(node_.get());
  for (const Entry& e : node_->entries) {
    if (it != state_->asked.end() && it->second.set.count(e.key) != 0) continue;
    const std::string known = join_list(accepted);
    throw ConfigError(e.key_mark, key_path(e.key),
                      known.empty() ? "unknown key (this mapping takes no keys)"
                                    : "unknown key (expected one of: " + known + ")");
  }
}

}  // namespace wtsim::yamlcfg
