#pragma once
// Derived sensor variants, a step of loading that acts on the merged YAML tree before it is
// validated (yamlcfg::Schema), so that what it produces is checked, and reported, as if it had
// been written out by hand:
//
// `imus.<name>: {extends: <variant>, set: {<key path>: value, ...}, description: ...}` is a copy
// of the variant it extends (itself resolved first: chains of up to 32 variants), with each
// `set:` entry applied by the rules of `overrides:` (the path must exist in the variant, but for a
// chain's `update_s` and `bits` and keys inside the optional mappings; `{scale: k}` and
// `{add: d}` change a number). The copy keeps the base's file:line:col, the set values their own.
//
// A chain's `update_s` and `bits` (which a derived variant's set: or an override may add) are
// read with the chain's stages (sensors_load.cpp) and applied by models::retime_chain, as
// `wtsim sweep` retimes a chain:
//   update_s: T   every stage that samples at the sensor's update (a FOG's or error model's
//                 period_s, a sampled output's, an unfiltered analog line's) gets T; they must
//                 share one period now, else it is refused naming them. An output's latency of n
//                 whole periods becomes n T (part of a period is refused).
//   bits: N       an output stage's word over its range becomes N bits; a computer stage's A/D
//                 gets at least N. An output quantised by an LSB has no word length: refused.
#include <string>
#include <vector>

#include "sim/config/yaml_reader.hpp"

namespace wtsim::sim {

/// Replaces every derived variant under `imus:` by its resolved copy, and lists each copy in
/// `copies` (base, variant, the key paths of its `set:`): an override of a base's key, from a
/// file's `overrides:` or --set (a Monte Carlo draw), reaches the variants derived from it, but
/// for what their own `set:` names, inside or around the key (yamlcfg::Editor::propagate).
void resolve_derived_variants(yamlcfg::Value& root, const yamlcfg::Editor& edit,
                              std::vector<yamlcfg::CopiedSubtree>& copies);

/// The key paths an override or a derived variant's `set:` may create: imus.*.<chain>.update_s, .bits.
const std::vector<std::string>& chain_parameter_keys();

}  // namespace wtsim::sim
