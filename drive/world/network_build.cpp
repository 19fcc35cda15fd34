#include "drive/world/network_build.h"

#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/names.h"
#include "common/text_file.h"
#include "drive/world/subprocess.h"

namespace fs = std::filesystem;

namespace alvinn::drive {

namespace {

// True when the SUMO network `file` has a lane (read until the first one).
bool has_a_lane(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (line.find("<lane ") != std::string::npos) return true;
  return false;
}

// Runs netconvert with `argv` (input options included) writing `out`: through the
// temporary every writer uses (common/text_file.h), so that only a complete network is
// renamed into place and a failure removes nothing but that temporary. Throws
// alvinn::Error naming `input` with netconvert's last words.
void run_netconvert(std::vector<std::string> argv, const std::string& input, const std::string& out,
                    const std::string& log, const std::string& what) {
  std::error_code ec;
  // An empty file is refused before netconvert, whose words for it ("No nodes loaded")
  // would not say that.
  if (fs::is_regular_file(input, ec) && fs::file_size(input, ec) == 0) {
    throw Error(input, "the " + what + " is empty");
  }
  const fs::path tmp = temporary_path(out);
  const FileLock owner = own_temporary(tmp);
  argv.insert(argv.end(), {"--no-warnings", "true", "-o", tmp.string()});
  fs::remove(log, ec);
  const int rc = run_command(argv, log);
  if (rc != 0 || !fs::is_regular_file(tmp)) {
    fs::remove(tmp, ec);
    throw Error(input, "netconvert refused the " + what + " (exit " + std::to_string(rc) +
                           "): " + tail_of_file(log, 4));
  }
  // netconvert accepts an extract without a single road it can use (and writes an empty
  // network, which SUMO then loads as nothing): that is the file's problem, said here.
  if (!has_a_lane(tmp)) {
    fs::remove(tmp, ec);
    throw Error(input, "netconvert made no road of the " + what +
                           (what == "network" ? " (it has no edges)"
                                              : " (no way in it is a road SUMO's OSM type map "
                                                "knows)"));
  }
  commit_temporary(tmp, out);
}

std::vector<std::string> osm_input(const std::string& osm_file) {
  std::vector<std::string> argv = {"netconvert", "--osm-files", osm_file};
  const std::vector<std::string> opts = osm_import_options();
  argv.insert(argv.end(), opts.begin(), opts.end());
  return argv;
}

}  // namespace

std::vector<std::string> osm_import_options() {
  return {"--type-files",         "/usr/share/sumo/data/typemap/osmNetconvert.typ.xml",
          "--geometry.remove",    "true",
          "--ramps.guess",        "true",
          "--junctions.join",     "true",
          "--tls.guess-signals",  "true",
          "--tls.discard-simple", "true",
          "--tls.join",           "true",
          "--edges.join",         "true"};
}

void import_osm(const std::string& osm_file, const std::string& out_file,
                const std::string& log_file) {
  if (!fs::is_regular_file(osm_file)) throw Error(osm_file, "OpenStreetMap file does not exist");
  const fs::path dir = fs::path(out_file).parent_path();
  if (!dir.empty()) fs::create_directories(dir);
  run_netconvert(osm_input(osm_file), osm_file, out_file, log_file, "OpenStreetMap file");
}

Scenario convert_network(const Scenario& in, const std::string& work_dir) {
  Scenario s = in;
  if (!in.sumocfg_file.empty()) return s;  // SUMO reads the configuration as it is
  // The output's path is made from the name: only a plain one keeps it inside work_dir.
  check_plain_name(s.name, "scenario name", in.source_file.empty() ? s.name : in.source_file);
  fs::create_directories(work_dir);
  const std::string out = (fs::path(work_dir) / (s.name + ".net.xml")).string();
  const std::string log = (fs::path(work_dir) / (s.name + ".netconvert.log")).string();
  std::vector<std::string> argv;
  std::string input, what = "network";
  if (!in.osm_file.empty()) {
    argv = osm_input(in.osm_file);
    input = in.osm_file;
    what = "OpenStreetMap file";
  } else if (!in.net_file.empty()) {
    argv = {"netconvert", "-s", in.net_file};
    input = in.net_file;
  } else {
    argv = {"netconvert", "-n", in.nodes_file, "-e", in.edges_file};
    input = in.edges_file;
  }
  argv.insert(argv.end(), {"--no-internal-links", "true"});
  run_netconvert(argv, input, out, log, what);
  s.net_file = out;
  return s;
}

std::string generate_network(const std::string& generator, std::uint64_t seed,
                             const std::string& dir, const std::string& source) {
  fs::create_directories(dir);
  const std::string out = (fs::path(dir) / "generated.net.xml").string();
  const std::string log = (fs::path(dir) / "netgenerate.log").string();
  std::vector<std::string> argv = {
      "netgenerate",   "--seed", std::to_string(seed), "--no-turnarounds", "true",
      "--no-warnings", "true"};
  if (generator == "grid") {
    argv.insert(argv.end(), {"--grid", "--grid.number", "4", "--grid.length", "200"});
  } else {
    // A random network with long edges and gentle geometry, big enough for long routes.
    argv.insert(argv.end(), {"--rand", "--rand.iterations", "60", "--rand.min-distance", "150",
                             "--rand.max-distance", "300", "--rand.min-angle", "60",
                             "--default.lanenumber", "1"});
  }
  run_netgenerate(std::move(argv), out, log, source);
  return out;
}

void run_netgenerate(std::vector<std::string> argv, const std::string& out,
                     const std::string& log, const std::string& source) {
  const fs::path tmp = temporary_path(out);
  const FileLock owner = own_temporary(tmp);
  argv.insert(argv.end(), {"-o", tmp.string()});
  std::error_code ec;
  fs::remove(log, ec);
  const int rc = run_command(argv, log);
  if (rc != 0 || !fs::is_regular_file(tmp)) {
    fs::remove(tmp, ec);
    throw Error(source,
                "netgenerate failed (exit " + std::to_string(rc) + "): " + tail_of_file(log, 4));
  }
  commit_temporary(tmp, out);
}

}  // namespace alvinn::drive
