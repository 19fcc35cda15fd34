#include "common/names.h"

#include "common/error.h"

namespace alvinn {
namespace {

bool allowed(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-' || c == '+' || c == ' ';
}

bool may_start(char c) { return allowed(c) && c != '.' && c != '-' && c != '+' && c != ' '; }

// 'c' for a printable character, else its code ("byte 0x0a").
std::string shown(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u < 0x7f) return std::string("'") + c + "'";
  static const char kHex[] = "0123456789abcdef";
  return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 15];
}

}  // namespace

std::string name_problem(std::string_view name) {
  if (name.empty()) return "is empty";
  if (name.size() > kMaxNameLength)
    return "is " + std::to_string(name.size()) + " characters long (at most " +
           std::to_string(kMaxNameLength) + ")";
  for (char c : name) {
    if (c == '/' || c == '\\') return "contains the path separator " + shown(c);
    if (!allowed(c)) return "contains " + shown(c);
  }
  if (!may_start(name.front())) return "starts with " + shown(name.front());
  if (name.back() == ' ') return "ends with a space";
  return "";
}

std::string plain_name_message(std::string_view name, const std::string& what) {
  const std::string problem = name_problem(name);
  if (problem.empty()) return "";
  // The name itself may hold anything: show it only up to a sane length, control bytes as '?'.
  std::string shown_name;
  for (char c : name.substr(0, 60)) {
    const auto u = static_cast<unsigned char>(c);
    shown_name += u < 0x20 || u == 0x7f ? '?' : c;
  }
  if (name.size() > 60) shown_name += "...";
  return what + " '" + shown_name + "' is not a plain name: it " + problem +
         " (a name is letters, digits, '.', '_', '-', '+' and inner spaces, starting with a "
         "letter, a digit or '_')";
}

void check_plain_name(std::string_view name, const std::string& what, const std::string& source) {
  const std::string message = plain_name_message(name, what);
  if (!message.empty()) throw Error(source, message);
}

std::string plain_name_from(std::string_view text) {
  std::string out;
  for (char c : text) out += allowed(c) ? c : '_';
  if (out.empty() || !may_start(out.front())) out.insert(out.begin(), '_');
  if (out.size() > kMaxNameLength) out.resize(kMaxNameLength);
  while (out.back() == ' ') out.back() = '_';
  return out;
}

}  // namespace alvinn
