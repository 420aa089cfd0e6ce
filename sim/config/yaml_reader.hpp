#pragma once
// Strict reading of YAML config files (STYLE.md "Strict config as plain structs").
//
// load() reads the root file and its includes into one merged tree, applies the command-line
// --set overrides, and keeps every file's bytes for the config digest. Map is the strict view a
// config loader walks to fill its parameter structs: each accessor reads one key and marks it
// consumed; done() then rejects every key nobody read, so a misspelt key is an error instead of a
// silently used default. Every error is a ConfigError whose message starts with the place it
// points at and the key path:
//
//   plant.yaml:12:18: cables.front.stiffness_N_m: expected a number > 0, found -40
//   --set cases[3].amplitude_deg=x: cases[3].amplitude_deg: expected a number, found "x"
//
// Numbers must be plain decimal literals (3, 0.5, -2.0e-3, 30.); hexadecimal, octal-looking,
// quoted, boolean-like and non-finite values are rejected with a hint. A key that is present with
// an empty value (`key:`) is null, which every accessor rejects, also the optional ones: only an
// absent key takes the default.
//
// Typical use:
//   const yamlcfg::Loaded cfg = yamlcfg::load(path, set_overrides);
//   yamlcfg::Map r = yamlcfg::root(cfg);
//   yamlcfg::Map cable = r.map("cable");
//   p.stiffness_N_m = cable.num("stiffness_N_m", yamlcfg::Bounds::positive());
//   p.damping_N_s_m = cable.num("damping_N_s_m", 0.0, yamlcfg::Bounds::nonnegative());
//   cable.done();
//   r.done();
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace wtsim::yamlcfg {

/// A place in the input. Lines and columns are 1-based. For a --set override, `file` is the
/// override as typed ("--set key=value") and line = column = 0; an error about a whole file
/// (e.g. it cannot be opened) also has line = 0.
struct Mark {
  std::string file;
  int line = 0;
  int column = 0;
};

/// "file:line:col", or only `file` when line == 0.
std::string to_string(const Mark& mark);

/// A user error in the configuration (bad file, bad syntax, bad or unknown key).
/// what() is "<mark>: <key.path>: <detail>", the key path left out when empty; detail is usually
/// "expected <X>, found <Y>".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(Mark mark, std::string key_path, const std::string& detail);
  const Mark& mark() const noexcept { return mark_; }
  const std::string& key_path() const noexcept { return key_path_; }

 private:
  Mark mark_;
  std::string key_path_;
};

/// Accepted range of a number. Every Bounds also demands a finite value.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;  ///< lo itself is excluded
  bool hi_open = true;  ///< hi itself is excluded

  static Bounds any();                              ///< finite
  static Bounds positive();                         ///< > 0
  static Bounds nonnegative();                      ///< >= 0
  static Bounds closed(double lo, double hi);       ///< [lo, hi]
  static Bounds open(double lo, double hi);         ///< (lo, hi)
  static Bounds open_closed(double lo, double hi);  ///< (lo, hi]
  static Bounds closed_open(double lo, double hi);  ///< [lo, hi)
  static Bounds at_least(double lo);                ///< >= lo
  static Bounds greater_than(double lo);            ///< > lo
  static Bounds at_most(double hi);                 ///< <= hi
  static Bounds less_than(double hi);               ///< < hi

  bool contains(double x) const;
  /// The range as text for messages: "> 0", "in [0, 1]", or "" for any().
  std::string describe() const;
};

struct Entry;

/// One node of the loaded tree: yaml-cpp's node copied together with the file it came from.
/// The tree is a plain tree (aliases are expanded), so every node has exactly one key path.
struct Value {
  enum class Kind { null, scalar, sequence, mapping };
  Kind kind = Kind::null;
  Mark mark;                   ///< where the node starts; for a null map value, its key's mark
  std::string text;            ///< scalar: the text without quotes
  bool quoted = false;         ///< scalar was quoted or a block scalar: a string, never a number
  std::vector<Value> items;    ///< sequence elements
  std::vector<Entry> entries;  ///< mapping entries in file order; keys are unique

  /// The value stored under `key` of a mapping, or nullptr.
  const Value* find(const std::string& key) const;
};

struct Entry {
  std::string key;
  Mark key_mark;
  Value value;
};

/// One entry of a file's top-level `overrides:` as it was applied: the key path as written, its
/// value as flow YAML (`0.5`, `{scale: 0.7}`), and the place of the key ("file:line:col").
struct AppliedOverride {
  std::string key;
  std::string value;
  std::string place;
};

/// The root file plus its includes, merged, with the overrides and --set applied.
struct Loaded {
  std::shared_ptr<const Value> root;  ///< the merged root mapping, without its `include` key
  /// Input of the config digest (config_sha256), to be hashed by the caller: for every file read,
  /// in order, "file <name length>:<name> <byte count>:<bytes>\n"; then for every override
  /// "set <length>:<key=value>\n". The length prefixes keep the concatenation unambiguous.
  std::string digest_material;
  std::vector<std::string> files;  ///< files read, in order (as named by the user / the include)
  std::vector<AppliedOverride> overrides;  ///< every file's `overrides:` entry, in the order applied
  std::vector<std::string> sets;           ///< the --set texts, in order
};

/// A subtree that Schema::resolve made as a copy of another (a derived variant, a copy of its base
/// with its `set:` edits): an override below `from` is the same override below `to`, so that
/// `--set imus.fog_analog.x=…` (a Monte Carlo draw of it) reaches the variants derived from
/// fog_analog as if the file had said it, except where the copy's own `edits` (key paths relative
/// to `to`) say otherwise.
struct CopiedSubtree {
  std::string from, to;              ///< key paths from the root: imus.fog_analog, imus.fog_ahrs
  std::vector<std::string> edits;    ///< relative to `to`: vertical_gyro
};

/// Edits of a merged tree by key path, under the rules of `overrides:` (load() below): the path's
/// parents must exist (an optional mapping the files leave out is created), and so must its leaf,
/// unless the leaf's key path matches one of `new_keys` or its parent is an optional mapping.
/// Every message is "<at>: <full key path>: ..." and the copies count against the node limit.
class Editor {
 public:
  Editor(const std::vector<std::string>& optional_mappings, const std::vector<std::string>& new_keys,
         std::size_t& node_count)
      : optional_(optional_mappings), new_keys_(new_keys), node_count_(node_count) {}

  /// Sets the node at `key_path` (keys joined by '.', indices as stages[2]) below `base`, whose own
  /// key path is `base_path` ("" for the root), to `value`; or, when `value` is `{scale: k}` or
  /// `{add: d}`, multiplies the number there by k or adds d to it.
  void assign(Value& base, const std::string& base_path, const std::string& key_path, const Value& value,
              const Mark& at) const;
  /// Counts the nodes of a copy of `v` against the limit of 1,000,000 (ConfigError at `at`).
  void charge(const Value& v, const Mark& at, const std::string& path) const;
  /// Whether `key_path` (concrete, such as imus.a.gyro.clock) is one of the optional mappings.
  bool optional_mapping(const std::string& key_path) const;
  /// After an edit of `key_path` (from the root) to `value`: the same edit of every copy made of a
  /// subtree holding it (CopiedSubtree), and of the copies' copies, where the copy has the key
  /// (or it is one of `new_keys`) and neither the copy's own edits nor a path in `kept` (edits the
  /// user made explicitly, before this one) name it, a path inside it or one around it.
  void propagate(Value& root, const std::vector<CopiedSubtree>& copies, const std::string& key_path,
                 const Value& value, const std::vector<std::string>& kept, const Mark& at) const;

 private:
  const std::vector<std::string>& optional_;
  const std::vector<std::string>& new_keys_;
  std::size_t& node_count_;
};

/// What a schema adds to load(): the patterns of optional mappings (as above) and of the keys an
/// override may create (`imus.*.gyro.update_s`), and a step on the merged tree before the
/// overrides (derived variants), which lists the copies it made.
struct Schema {
  std::vector<std::string> optional_mappings;
  std::vector<std::string> new_keys;
  std::function<void(Value& root, const Editor& edit, std::vector<CopiedSubtree>& copies)> resolve;
  /// Non-empty: the root file may hold a sequence at its root instead of a mapping, read as the
  /// mapping {sequence_root_key: that sequence} (a dispersions file's short form).
  std::string sequence_root_key;
};

/// What a node is, as a message's "found ..." shows it.
std::string describe_value(const Value& v);

/// The tree as YAML that load() reads back into the same tree (marks aside): block mappings,
/// sequences without mappings in flow style, scalars as written (plain when they can be, else
/// double-quoted, as quoted ones always are). `flow`: the whole node on one line.
std::string emit_yaml(const Value& v, bool flow = false);

/// Loads `path` (one YAML document; the root must be a mapping) and, recursively, the files
/// named by its top-level `include:` (a file name or a sequence of them, relative to the
/// including file's directory). The included files' top-level keys are merged into the root; a
/// top-level key defined twice is an error naming both places, as are include cycles and a file
/// included twice. Then each override "a.b.c=value" is applied in order: the value text is
/// parsed as a YAML scalar or flow node (`x=[1, 2, 3]`), the parent a.b (which may index into
/// sequences: `cases[2].amplitude_deg=3`) must exist and be a mapping, and the leaf key may be
/// new (so that done() reports a misspelt one, located at the --set text). A parent the files
/// leave out is created, empty, when its key path matches one of `optional_mappings`: patterns of
/// the mappings the schema makes optional, keys joined by '.', `*` for any one key, `[*]` for any
/// index (`imus.*.gyro.clock`, `cases[*].initial_state`). Any other missing parent is an error,
/// so a misspelt variant or cable name is not taken for a new one. An override of a key below a
/// subtree the schema's resolve step copied (CopiedSubtree) is applied to the copies as well
/// (Editor::propagate), so a file's `overrides:` and --set behave as an edit of the file would.
/// Each file is read once: the bytes hashed into digest_material are the bytes parsed.
/// Rejected, as ConfigError: unreadable files, anything but a regular file, a file over 4 MiB
/// (checked before it is read), YAML syntax errors, more than one document, a
/// root that is not a mapping, duplicate keys at any depth, non-scalar keys, YAML tags, nesting
/// deeper than 64 levels, more than 1,000,000 nodes (aliases counted at every use), alias cycles,
/// includes nested more than 32 files deep (the root is the first), and text that is not UTF-8:
/// the path, any key or scalar, any override. Messages show a key that is long or holds control
/// characters as a quoted excerpt (io::quote) in its key path, and an override likewise.
Loaded load(const std::string& path, const std::vector<std::string>& overrides = {},
            const std::vector<std::string>& optional_mappings = {});
/// As above with a schema's steps. In order: the root file and its includes are read; files
/// included side by side may not share a top-level key; a file's own keys then merge with what it
/// includes: a mapping with the included mapping of the same key (key by key, at any depth), its
/// top-level `cases:` list appended to the included one, and any other key in both (a scalar, a
/// sequence, a mapping against a scalar) is an error naming both places. Each file's top-level
/// `overrides:` (a mapping of key paths to values) is taken out as it is read. Then
/// schema.resolve, then every file's overrides (an included file's before its includer's, each in
/// its order, by Editor::assign), then the --set texts (which may also be `{scale: k}` or
/// `{add: d}`).
Loaded load(const std::string& path, const std::vector<std::string>& overrides, const Schema& schema);

/// Whether load() may start from the tree an earlier load of the same root file and schema left
/// (before its --set texts), and how it tells that the files have not changed since.
enum class Reuse {
  checked,  ///< the files are read again and their bytes compared: any change loads afresh
  /// the earlier tree as it is, no file read: for the many loads of one run (a Monte Carlo
  /// sample of a scenario the run has read whole), which then see the bytes the run's digest
  /// covers even if a file changes under it. With no earlier tree, as `checked`.
  trusted,
};
/// A top-level subtree the caller of a load will not read (a Monte Carlo sample's scenario skips
/// the sensor variants it does not fly): from an earlier tree (Reuse) it is copied empty, its kind
/// and place kept, unless an override, a copy the schema's resolve step made (CopiedSubtree) or
/// a file's override reaches it. With `except`, the subtree is a mapping and only its children
/// not named there are left empty (each under the same rule); they are still there, unread.
struct Unread {
  std::string key;                  ///< top-level key: imus, rig_instruments, cases
  std::vector<std::string> except;  ///< children read whole (empty: none read)
};
Loaded load(const std::string& path, const std::vector<std::string>& overrides, const Schema& schema, Reuse reuse,
            const std::vector<Unread>& unread = {});

/// Strict view of one mapping of a Loaded tree at a key path. Copies share the record of which
/// keys were read, as do all views of the same mapping obtained from one root() call.
class Map {
 public:
  /// Plain decimal number within `b`.
  double num(const std::string& key, Bounds b = Bounds::any());
  double num(const std::string& key, double def, Bounds b = Bounds::any());
  /// Plain decimal integer (no fraction, no exponent) in [lo, hi].
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi);
  std::int64_t integer(const std::string& key, std::int64_t def, std::int64_t lo, std::int64_t hi);
  /// Exactly `true` or `false`.
  bool boolean(const std::string& key);
  bool boolean(const std::string& key, bool def);
  /// Any scalar, quoted or not, as its text.
  std::string str(const std::string& key);
  std::string str(const std::string& key, const std::string& def);
  /// A string out of `allowed`; the error lists them.
  std::string choice(const std::string& key, const std::vector<std::string>& allowed);
  std::string choice(const std::string& key, const std::string& def, const std::vector<std::string>& allowed);
  /// A sequence of exactly 3 numbers, each within `b`.
  Eigen::Vector3d vec3(const std::string& key, Bounds b = Bounds::any());
  Eigen::Vector3d vec3(const std::string& key, const Eigen::Vector3d& def, Bounds b = Bounds::any());
  /// A sequence of rows, each a sequence of numbers within `b`, all rows of equal length.
  /// rows / cols = -1: any count >= 1.
  Eigen::MatrixXd matrix(const std::string& key, int rows, int cols, Bounds b = Bounds::any());
  /// A sequence of min_len..max_len numbers, each within `b`.
  std::vector<double> num_list(const std::string& key, std::size_t min_len, std::size_t max_len,
                               Bounds b = Bounds::any());
  /// A sequence (possibly empty) of scalars.
  std::vector<std::string> str_list(const std::string& key);

  /// Whether the key is present (whatever its value). Does not consume it.
  bool has(const std::string& key) const;
  /// A nested mapping, path "<path>.<key>".
  Map map(const std::string& key);
  /// A sequence (possibly empty) of mappings, paths "<path>.<key>[i]".
  std::vector<Map> map_list(const std::string& key);
  /// The keys present, in file order. Does not consume them.
  std::vector<std::string> keys() const;
  /// Marks `key` as read, e.g. a key that another part of the loader handles.
  void consume(const std::string& key);

  /// Throws "<mark(key)>: <path.key>: expected <expected>, found <found>".
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const std::string& found) const;
  /// As fail, but the mark is the key's own (for a key that is itself wrong, such as a name).
  [[noreturn]] void fail_key(const std::string& key, const std::string& expected, const std::string& found) const;
  /// Throws "<mark()>: <path>: <message>".
  [[noreturn]] void fail_here(const std::string& message) const;
  Mark mark() const;                                 ///< where this mapping starts
  Mark mark(const std::string& key) const;           ///< the key's value, or this mapping if absent
  const std::string& path() const { return path_; }  ///< "" for the root, "airframe", "cases[3]"
  /// Throws for the first key (in file order) that no accessor or consume() asked for:
  /// "<key mark>: <path.key>: unknown key (expected one of: a, b, c)", listing the keys asked for.
  void done() const;
  /// As done(), but the message lists `accepted`: every key this mapping may hold, for a mapping
  /// whose readers ask for some keys only in some cases (a case's keys depend on its input).
  void done(const std::vector<std::string>& accepted) const;

 private:
  struct State;
  friend Map root(const Loaded& loaded);
  Map(std::shared_ptr<const Value> node, std::shared_ptr<State> state, std::string path);

  std::string key_path(const std::string& key) const;
  /// Records `key` as asked for and returns its value, or nullptr when absent.
  const Value* lookup(const std::string& key);
  /// As lookup, but a missing key is an error describing `expected`.
  const Value& require(const std::string& key, const std::string& expected);
  Map child(const Value& node, std::string path) const;

  std::shared_ptr<const Value> node_;  // aliases into the Loaded tree, keeping it alive
  std::shared_ptr<State> state_;
  std::string path_;
};

/// Strict view of the merged root. Each call starts a fresh record of consumed keys.
Map root(const Loaded& loaded);

}  // namespace wtsim::yamlcfg
