// Whole numbers read from JSON. nlohmann's get<int>() truncates 3.7 to 3, wraps -5 into a
// huge size_t, and converts 1e22 with undefined behaviour (the suite fuzzer found that one):
// every integer the project reads from a file goes through these instead. Header-only, so
// common itself needs no JSON library; the callers link nlohmann_json.
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace alvinn {

// Whether `v` is a JSON integer (not a fraction, not a float like 1e22) that T holds.
template <class T>
bool json_holds_whole(const nlohmann::json& v) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  if (v.is_number_unsigned()) {
    return v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
  }
  if (v.is_number_integer()) {
    const std::int64_t i = v.get<std::int64_t>();
    if constexpr (std::is_unsigned_v<T>) return i >= 0;
    return i >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
           i <= static_cast<std::int64_t>(std::numeric_limits<T>::max());
  }
  return false;
}

// "[0, 4294967295]" for T = std::uint32_t: the values T holds.
template <class T>
std::string json_whole_bounds() {
  std::string b = "[";
  b += std::to_string(std::numeric_limits<T>::min());
  b += ", ";
  b += std::to_string(std::numeric_limits<T>::max());
  b += "]";
  return b;
}

// obj[key] as a T. Throws what nlohmann's at() throws when the key is missing, and
// std::range_error ("'seed': 1e+22 is not a whole number in [0, ...]") when it is not a
// JSON integer that T holds.
template <class T>
T json_whole(const nlohmann::json& obj, const char* key) {
  const nlohmann::json& v = obj.at(key);
  if (!json_holds_whole<T>(v)) {
    // Appended piece by piece: GCC 12 at -O3 warns falsely (-Wrestrict) on the chain of +.
    std::string m = "'";
    m += key;
    m += "': ";
    m += v.dump();
    m += " is not a whole number in ";
    m += json_whole_bounds<T>();
    throw std::range_error(m);
  }
  return v.get<T>();
}

}  // namespace alvinn
