#include "common/config_keys.h"

#include <cmath>
#include <cstdio>

#include "common/number_text.h"

namespace alvinn {
namespace {

// A bound for messages: whole numbers without an exponent ("100000", not "1e+05").
std::string bound_text(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    return std::to_string(static_cast<long long>(v));
  }
  return shortest_text(v);
}

}  // namespace

bool Range::contains(double v) const {
  if (std::isinf(lo) && std::isinf(hi) && lo < 0 && hi > 0) return true;
  if (!(lo_open ? v > lo : v >= lo)) return false;
  return hi_open ? v < hi : v <= hi;
}

std::string Range::describe() const {
  if (integer) {
    const std::string l = bound_text(lo);
    if (std::isinf(hi)) return "at least " + l;
    return "in " + l + ".." + bound_text(hi);
  }
  return std::string("in ") + (lo_open ? "(" : "[") + bound_text(lo) + ", " + bound_text(hi) +
         (hi_open ? ")" : "]");
}

std::string toml_quoted(const std::string& text) {
  // A TOML basic string: '"' and '\\' escaped, and every control character (U+0000 to
  // U+001F and U+007F, which TOML forbids raw) as \uXXXX, so what a reader accepted (an
  // escaped "\f" in a route) is written back readable.
  std::string s = "\"";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      s += '\\';
      s += c;
    } else if (u < 0x20 || u == 0x7f) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04X", u);
      s += esc;
    } else {
      s += c;
    }
  }
  return s + "\"";
}

std::string toml_value(double v) { return shortest_text(v); }

std::string toml_value(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + toml_quoted(v[i]);
  return s + "]";
}

std::string toml_value(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + shortest_text(v[i]);
  return s + "]";
}

}  // namespace alvinn
