#pragma once
// Config files described by a table of keys, so that each key is declared once: its section
// and name, the member it sets, its range and its help. The table drives reading (a format
// adapter, e.g. drive/world/toml_keys.h, walks it), range checks (every problem collected),
// and writing back (write_toml: the shortest number text that reads back the same).
//
//   const ConfigKey<Settings> kKeys[] = {
//       {"run", "workers", int_key<Settings>([](Settings& s) -> int& { return s.workers; }),
//        Range::integers(1, 64), "worker processes"},
//   };

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "common/problems.h"

namespace alvinn {

// Where a number may lie: [lo, hi], either end open; integers are reported as "lo..hi".
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool integer = false;

  // Any value (strings, booleans, lists of names: no range).
  static Range any() { return {}; }
  // Whole numbers lo..hi (no upper end by default).
  static Range integers(double lo, double hi = std::numeric_limits<double>::infinity()) {
    return {lo, hi, false, false, true};
  }
  // [lo, hi], (lo, hi) and [lo, hi).
  static Range closed(double lo, double hi) { return {lo, hi, false, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true, false}; }
  static Range half_open(double lo, double hi) { return {lo, hi, false, true, false}; }

  // True when v lies in the range (NaN never does, unless the range is any()).
  bool contains(double v) const;
  // "in 1..64", "at least 1", "in [0, 1)", "in (0, 1)".
  std::string describe() const;
};

// A key whose value is one of a few names (an enum), read and written as text.
template <class Config>
struct ChoiceKey {
  std::string (*get)(const Config&);
  bool (*set)(Config&, const std::string&);  // false for a name that is not a choice
  const char* choices;                       // for messages: "indicator, exponential or linear"
};

// The member a key sets, by type.
template <class Config>
using KeyTarget = std::variant<int& (*)(Config&), std::uint64_t& (*)(Config&), double& (*)(Config&),
                               bool& (*)(Config&), std::string& (*)(Config&),
                               std::vector<std::string>& (*)(Config&),
                               std::vector<double>& (*)(Config&), ChoiceKey<Config>>;

// One key of a config file.
template <class Config>
struct ConfigKey {
  const char* section;  // e.g. "training"; "" for a top-level key (before any section)
  const char* name;     // e.g. "epochs"
  KeyTarget<Config> target;
  Range range;       // of the number, or of every number of a list
  const char* help;  // one line for --print-config
  // "training.epochs" ("name" for a top-level key of section ""), the name problems use.
  std::string full_name() const {
    return *section ? std::string(section) + "." + name : std::string(name);
  }
};

// Range problems of every numeric key of `c` ("training.epochs must be in 1..1000").
template <class Config>
void check_ranges(std::span<const ConfigKey<Config>> keys, const Config& c, Problems& p) {
  Config copy = c;
  for (const auto& k : keys) {
    const std::string what = k.full_name() + " must be " + k.range.describe();
    std::visit(
        [&](auto&& target) {
          using T = std::decay_t<decltype(target)>;
          if constexpr (std::is_same_v<T, int& (*)(Config&)> ||
                        std::is_same_v<T, double& (*)(Config&)>) {
            p.need(k.range.contains(static_cast<double>(target(copy))), what);
          } else if constexpr (std::is_same_v<T, std::uint64_t& (*)(Config&)>) {
            p.need(k.range.contains(static_cast<double>(target(copy))), what);
          } else if constexpr (std::is_same_v<T, std::vector<double>& (*)(Config&)>) {
            bool ok = true;
            for (double v : target(copy)) ok = ok && k.range.contains(v);
            p.need(ok, k.full_name() + " values must be " + k.range.describe());
          }
        },
        k.target);
  }
}

// Text helpers of write_toml, also for adapters.
std::string toml_quoted(const std::string& text);
std::string toml_value(double v);
std::string toml_value(const std::vector<std::string>& v);
std::string toml_value(const std::vector<double>& v);

// `c` as TOML: `header` (comment lines), then one [section] per run of keys of the same
// section, blank lines between sections; with `with_help`, each key's help as a comment
// above it. Numbers in their shortest round-trip form.
template <class Config>
std::string write_toml(std::span<const ConfigKey<Config>> keys, const Config& c,
                       const std::string& header, bool with_help) {
  Config copy = c;
  std::string out = header;
  std::string section;
  for (const auto& k : keys) {
    if (section != k.section) {  // top-level keys ("") come first and need no header
      out += (section.empty() ? "[" : "\n[") + std::string(k.section) + "]\n";
      section = k.section;
    }
    if (with_help && k.help && *k.help) out += "# " + std::string(k.help) + "\n";
    std::string value = std::visit(
        [&](auto&& target) -> std::string {
          using T = std::decay_t<decltype(target)>;
          if constexpr (std::is_same_v<T, ChoiceKey<Config>>) {
            return toml_quoted(target.get(copy));
          } else {
            auto& v = target(copy);
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, bool>)
              return v ? "true" : "false";
            else if constexpr (std::is_same_v<V, int> || std::is_same_v<V, std::uint64_t>)
              return std::to_string(v);
            else if constexpr (std::is_same_v<V, std::string>)
              return toml_quoted(v);
            else
              return toml_value(v);
          }
        },
        k.target);
    out += std::string(k.name) + " = " + value + "\n";
  }
  return out;
}

}  // namespace alvinn
