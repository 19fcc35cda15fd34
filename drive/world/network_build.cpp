#include "drive/world/network_build.h"

#include <filesystem>
#include <vector>

#include "common/error.h"
#include "common/names.h"
#include "common/text_file.h"
#include "drive/world/subprocess.h"

namespace fs = std::filesystem;

namespace alvinn::drive {

Scenario convert_network(const Scenario& in, const std::string& work_dir) {
  Scenario s = in;
  if (!in.sumocfg_file.empty()) return s;  // SUMO reads the configuration as it is
  // The output's path is made from the name: only a plain one keeps it inside work_dir.
  check_plain_name(s.name, "scenario name", in.source_file.empty() ? s.name : in.source_file);
  fs::create_directories(work_dir);
  const std::string out = (fs::path(work_dir) / (s.name + ".net.xml")).string();
  const std::string log = (fs::path(work_dir) / (s.name + ".netconvert.log")).string();
  std::vector<std::string> argv = {"netconvert"};
  std::string input;
  if (!in.net_file.empty()) {
    argv.insert(argv.end(), {"-s", in.net_file});
    input = in.net_file;
  } else {
    argv.insert(argv.end(), {"-n", in.nodes_file, "-e", in.edges_file});
    input = in.edges_file;
  }
  // netconvert writes the temporary every writer uses (common/text_file.h); only a complete
  // network is renamed into place, and a failure removes nothing but that temporary.
  const fs::path tmp = temporary_path(out);
  const FileLock owner = own_temporary(tmp);
  argv.insert(argv.end(),
              {"--no-internal-links", "true", "--no-warnings", "true", "-o", tmp.string()});
  std::error_code ec;
  fs::remove(log, ec);
  const int rc = run_command(argv, log);
  if (rc != 0 || !fs::is_regular_file(tmp)) {
    fs::remove(tmp, ec);
    throw Error(input, "netconvert refused the network (exit " + std::to_string(rc) +
                           "): " + tail_of_file(log, 4));
  }
  commit_temporary(tmp, out);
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
  return out;
}

}  // namespace alvinn::drive
