// Writes the OpenStreetMap extracts the tests build (osm_fixtures.h) into a folder, so that
// tools/acceptance-sweep.sh drives the very same extracts: town.osm, motorway.osm,
// circuit.osm.   write_osm_fixtures OUT_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "osm_fixtures.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  namespace t = alvinn::drive::testing;
  const std::filesystem::path dir(argv[1]);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::pair<const char*, std::string> files[] = {
      {"town.osm", t::osm_town()}, {"motorway.osm", t::osm_motorway()},
      {"circuit.osm", t::osm_circuit()}};
  for (const auto& [name, text] : files) {
    const std::filesystem::path p = dir / name;
    std::ofstream out(p, std::ios::binary);
    out << text;
    if (!out.flush()) {
      std::fprintf(stderr, "%s: cannot write the file\n", p.string().c_str());
      return 1;
    }
  }
  return 0;
}
