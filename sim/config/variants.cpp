#include "sim/config/variants.hpp"

#include <algorithm>
#include <unordered_map>

#include "sim/config/names.hpp"
#include "sim/io/text.hpp"

namespace wtsim::sim {

namespace {

using yamlcfg::ConfigError;
using yamlcfg::Entry;
using yamlcfg::Value;

constexpr std::size_t kMaxExtendsDepth = 32;  // as includes: a chain of derivations, not a tree walk
const char* const kChains[] = {"gyro", "accel", "vertical_gyro", "position", "heading"};

Value* find(Value& map, const std::string& key) {
  if (map.kind != Value::Kind::mapping) return nullptr;
  for (Entry& e : map.entries)
    if (e.key == key) return &e.value;
  return nullptr;
}

Entry* find_entry(Value& map, const std::string& key) {
  for (Entry& e : map.entries)
    if (e.key == key) return &e;
  return nullptr;
}

/// A variant's name in a key path: as written when it is a safe name (names.hpp), else quoted
/// (the name's own check, later, says what is wrong with it).
std::string shown_name(const std::string& name) {
  return safe_name_problem(name).empty() ? name : io::quote(name);
}

class Resolver {
 public:
  Resolver(Value& imus, const yamlcfg::Editor& edit, std::vector<yamlcfg::CopiedSubtree>& copies)
      : imus_(imus), edit_(edit), copies_(copies) {}

  void run() {
    for (Entry& e : imus_.entries) resolve(e);
  }

 private:
  enum class State { unvisited, resolving, done };

  void resolve(Entry& variant) {
    State& state = state_[variant.key];
    if (state == State::done) return;
    const Value* ext = variant.value.kind == Value::Kind::mapping ? variant.value.find("extends") : nullptr;
    if (ext == nullptr) {
      state = State::done;
      return;
    }
    const std::string path = "imus." + shown_name(variant.key);
    if (ext->kind != Value::Kind::scalar || ext->text.empty())
      throw ConfigError(ext->mark, path + ".extends",
                        "expected the name of the variant it extends, found " + yamlcfg::describe_value(*ext));
    Entry* base = find_entry(imus_, ext->text);
    if (base == nullptr) {
      std::string names;
      for (const Entry& e : imus_.entries)
        if (e.key != variant.key) names += (names.empty() ? "" : ", ") + shown_name(e.key);
      throw ConfigError(ext->mark, path + ".extends",
                        "expected the name of a variant under imus: (one of: " + names + "), found " +
                            io::quote(ext->text));
    }
    const State base_state = state_[base->key];
    if (base == &variant || base_state == State::resolving) {
      std::string cycle;
      const auto from = std::find(chain_.begin(), chain_.end(), base->key);
      for (auto it = from; it != chain_.end(); ++it) cycle += shown_name(*it) + " -> ";
      cycle += shown_name(variant.key) + " -> " + shown_name(base->key);
      throw ConfigError(ext->mark, path + ".extends",
                        "expected a base that does not lead back to this variant, found an extends cycle: " + cycle);
    }
    if (chain_.size() + 1 >= kMaxExtendsDepth)
      throw ConfigError(ext->mark, path + ".extends",
                        "expected variants derived at most " + std::to_string(kMaxExtendsDepth) +
                            " deep, found a longer extends chain from " + shown_name(chain_.front()));
    state_[variant.key] = State::resolving;
    chain_.push_back(variant.key);
    resolve(*base);
    chain_.pop_back();
    yamlcfg::CopiedSubtree copy{"imus." + shown_name(base->key), path, {}};
    if (const Value* set = variant.value.find("set"); set != nullptr && set->kind == Value::Kind::mapping)
      for (const Entry& e : set->entries) copy.edits.push_back(e.key);
    variant.value = derived(variant, *base, path);
    state_[variant.key] = State::done;
    // Names that are not safe fail their own check later; an override is not carried to them.
    if (safe_name_problem(variant.key).empty() && safe_name_problem(base->key).empty()) copies_.push_back(std::move(copy));
  }

  /// The base's resolved copy with the derived variant's description and `set:` entries.
  Value derived(const Entry& variant, const Entry& base, const std::string& path) const {
    const Value& d = variant.value;
    const Value* set = d.find("set");
    const Value* description = d.find("description");
    for (const Entry& e : d.entries)
      if (e.key != "extends" && e.key != "set" && e.key != "description")
        throw ConfigError(e.key_mark, path + "." + e.key,
                          "unknown key of a derived variant (expected one of: extends, set, description; change the "
                          "base's keys through set:)");
    if (set != nullptr && set->kind != Value::Kind::mapping)
      throw ConfigError(set->mark, path + ".set",
                        "expected a mapping of key paths inside the variant to values (gyro.update_s: 0.002), found " +
                            yamlcfg::describe_value(*set));
    Value out = base.value;
    edit_.charge(out, variant.key_mark, path);
    out.mark = d.mark;
    Value text;
    if (description != nullptr) {
      text = *description;
    } else {
      text.kind = Value::Kind::scalar;
      text.mark = variant.key_mark;
      text.quoted = true;
      text.text = base.key + (set && !set->entries.empty() ? " with" : ", unchanged");
      for (std::size_t i = 0; set && i < set->entries.size(); ++i)
        text.text += (i ? ", " : " ") + set->entries[i].key + " = " + yamlcfg::emit_yaml(set->entries[i].value, true);
    }
    if (Value* own = find(out, "description")) *own = text;
    else out.entries.insert(out.entries.begin(), Entry{"description", variant.key_mark, text});
    if (set != nullptr)
      for (const Entry& e : set->entries) edit_.assign(out, path, e.key, e.value, e.key_mark);
    return out;
  }

  Value& imus_;
  const yamlcfg::Editor& edit_;
  std::vector<yamlcfg::CopiedSubtree>& copies_;
  std::unordered_map<std::string, State> state_;
  std::vector<std::string> chain_;  // the variants being resolved, outermost first
};

}  // namespace

void resolve_derived_variants(Value& root, const yamlcfg::Editor& edit, std::vector<yamlcfg::CopiedSubtree>& copies) {
  Value* imus = find(root, "imus");
  if (imus == nullptr || imus->kind != Value::Kind::mapping) return;  // the loader's own checks report it
  Resolver(*imus, edit, copies).run();
}

const std::vector<std::string>& chain_parameter_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const char* c : kChains)
      for (const char* p : {"update_s", "bits"}) k.push_back(std::string("imus.*.") + c + "." + p);
    return k;
  }();
  return keys;
}

}  // namespace wtsim::sim
