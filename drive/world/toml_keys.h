#pragma once
// Reading TOML config files through a table of keys (common/config_keys.h): the scenario
// files and the DAgger experiment config. Every problem is collected (unknown sections and
// keys, wrong types, unknown choices), never only the first.

#include <toml++/toml.h>

#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "common/config_keys.h"
#include "common/error.h"
#include "common/problems.h"

namespace alvinn::drive {

// Parses TOML `text`; `file` names it in errors. Throws alvinn::Error(file, "malformed TOML
// at line L, column C: ...") when it is not TOML.
toml::table parse_toml(std::string_view text, const std::string& file);

// Adds "unknown key 'PREFIXKEY'" for each key of `table` not in `known`.
void check_known_keys(const toml::table& table, const std::string& prefix,
                      std::span<const std::string_view> known, Problems& p);

// Reads every key of `keys` present in `root` into `c` (absent keys keep their values) and
// reports unknown sections and keys and wrong types: the keys' sections are the only tables.
// Keys of section "" are top-level keys.
template <class Config>
void read_toml_keys(const toml::table& root, std::span<const ConfigKey<Config>> keys, Config& c,
                    Problems& p) {
  std::vector<std::string_view> sections, top_level;
  for (const auto& k : keys) {
    if (!*k.section)
      top_level.push_back(k.name);
    else if (sections.empty() || sections.back() != k.section)
      sections.push_back(k.section);
  }
  for (const auto& [name, node] : root) {
    bool section = false, key = false;
    for (auto s : sections) section = section || name.str() == s;
    for (auto s : top_level) key = key || name.str() == s;
    const std::string n(name.str());
    if (section && !node.is_table()) {
      p.add("'" + n + "' must be a table ([" + n + "])");
    } else if (!section && !key) {
      p.add((node.is_table() ? "unknown section '" : "unknown key '") + n + "'");
    }
  }
  for (auto s : sections) {
    const toml::table* t = root[s].as_table();
    if (!t) continue;
    std::vector<std::string_view> names;
    for (const auto& k : keys)
      if (s == k.section) names.push_back(k.name);
    check_known_keys(*t, std::string(s) + ".", names, p);
  }
  for (const auto& k : keys) {
    const toml::table* t = *k.section ? root[k.section].as_table() : &root;
    const toml::node* n = t ? t->get(k.name) : nullptr;
    if (!n) continue;
    const std::string key = k.full_name();
    std::visit(
        [&](auto&& target) {
          using T = std::decay_t<decltype(target)>;
          if constexpr (std::is_same_v<T, ChoiceKey<Config>>) {
            if (!n->is_string()) return p.add(key + ": expected a string");
            const std::string v = *n->value<std::string>();
            if (!target.set(c, v)) p.add(key + ": '" + v + "' is not " + target.choices);
          } else {
            auto& v = target(c);
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, bool>) {
              if (!n->is_boolean()) return p.add(key + ": expected true or false");
              v = *n->value<bool>();
            } else if constexpr (std::is_same_v<V, int>) {
              if (!n->is_integer()) return p.add(key + ": expected an integer");
              v = static_cast<int>(*n->value<std::int64_t>());
            } else if constexpr (std::is_same_v<V, std::uint64_t>) {
              if (!n->is_integer() || *n->value<std::int64_t>() < 0)
                return p.add(key + ": expected a non-negative integer");
              v = static_cast<std::uint64_t>(*n->value<std::int64_t>());
            } else if constexpr (std::is_same_v<V, double>) {
              if (!n->is_number()) return p.add(key + ": expected a number");
              v = *n->value<double>();
            } else if constexpr (std::is_same_v<V, std::string>) {
              if (!n->is_string()) return p.add(key + ": expected a string");
              v = *n->value<std::string>();
            } else {
              using E = typename V::value_type;
              constexpr bool strings = std::is_same_v<E, std::string>;
              const char* want =
                  strings ? ": expected an array of strings" : ": expected an array of numbers";
              const toml::array* a = n->as_array();
              if (!a) return p.add(key + want);
              V out;
              for (const auto& e : *a) {
                if (strings ? !e.is_string() : !e.is_number()) return p.add(key + want);
                out.push_back(*e.template value<E>());
              }
              v = std::move(out);
            }
          }
        },
        k.target);
  }
}

}  // namespace alvinn::drive
