#include "drive/world/toml_keys.h"

#include <sstream>

namespace alvinn::drive {

toml::table parse_toml(std::string_view text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "malformed TOML at line " << e.source().begin.line << ", column "
       << e.source().begin.column << ": " << e.description();
    throw Error(file, os.str());
  }
}

void check_known_keys(const toml::table& table, const std::string& prefix,
                      std::span<const std::string_view> known, Problems& p) {
  for (const auto& [k, v] : table) {
    bool ok = false;
    for (auto n : known) ok = ok || k.str() == n;
    if (!ok) p.add("unknown key '" + prefix + std::string(k.str()) + "'");
  }
}

}  // namespace alvinn::drive
