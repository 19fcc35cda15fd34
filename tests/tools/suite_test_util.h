#pragma once
// Helpers shared by the suite, `alvinn bench` and leaderboard tests: temporary folders, running the alvinn
// binary, reading files, and synthetic episode outcomes for a suite.

#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/hash.h"
#include "drive/episodes/stats.h"
#include "drive/suites/suite.h"
#include "tests/alvinn_binary.h"

namespace alvinn::testing {

// A fresh folder under the build tree, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = std::string(ALVINN_BINARY_DIR) + "/tmp-bench-XXXXXX";
    std::filesystem::create_directories(ALVINN_BINARY_DIR);
    path_ = mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A results file's text with its results hash made right again after an edit: anyone can
// do this (the hash is no signature), which is why `leaderboard --verify` exists.
inline std::string rehashed_results(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  nlohmann::json hashed = j;
  hashed.erase("results_hash");
  hashed.erase("run");
  j["results_hash"] = hex64(fnv1a64_text(hashed.dump()));
  return j.dump(1) + "\n";
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Runs a shell command line; returns its exit status (-1 when it could not run).
inline int run_shell(const std::string& command) {
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Outcomes for every episode of `suite`: each episode drives its full length at 10 m/s
// with `interventions` interventions, one lane departure per intervention and `collisions`.
// Loads the page `html` in real headless Chromium (no network, a fresh profile in `dir`, a
// 1280 x 900 window);
// returns the DOM after its scripts ran and puts Chromium's log (console messages included)
// into `log`, and its exit code into `code`.
inline std::string chromium_dump_dom(const std::filesystem::path& dir, const std::string& html,
                                     std::string& log, int& code) {
  const std::string cmd =
      "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--disable-quic --disable-extensions --window-size=1280,900 --user-data-dir=" +
      (dir / "profile").string() + " --enable-logging=stderr --v=0 --dump-dom file://" + html +
      " > " + (dir / "dom.html").string() + " 2> " + (dir / "chromium.log").string();
  code = run_shell(cmd);
  log = read_text((dir / "chromium.log").string());
  return read_text((dir / "dom.html").string());
}

inline std::vector<drive::EpisodeOutcome> synthetic_outcomes(const drive::Suite& suite,
                                                             int interventions, int collisions) {
  std::vector<drive::EpisodeOutcome> out;
  for (const auto& e : drive::suite_episodes(suite)) {
    drive::EpisodeOutcome o;
    o.index = e.index;
    o.seed = e.seed;
    o.ok = true;
    o.attempts = 1;
    auto& m = o.result.metrics;
    m.distance_m = suite.conditions[e.condition].length_m;
    m.elapsed_s = m.distance_m / 10.0;
    m.steps = static_cast<std::int64_t>(m.elapsed_s * 10);
    m.interventions = interventions;
    m.collisions = collisions;
    m.lane_departures = interventions;
    m.sum_abs_offset_m = 0.1 * m.steps;
    m.max_abs_offset_m = 0.9;
    o.result.end_reason = "distance";
    out.push_back(o);
  }
  return out;
}

}  // namespace alvinn::testing
