#pragma once
// Helpers shared by the drive tests: a scratch folder in the build tree and tiny networks.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "common/error.h"
#include "drive/world/scenario.h"

namespace alvinn::drive::testing {

// A fresh folder under the build directory, removed at the end of the test.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) {
    path_ = std::filesystem::path(ALVINN_BINARY_DIR) / "test-scratch" /
            (name + "-" + std::to_string(getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The message of the alvinn::Error that f throws ("" when it throws none).
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

// The whole file as text ("" when it cannot be read).
inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A straight 1 km one-lane road from (0,0) to (1000,0) and back (edges "fwd" and "back"),
// as a scenario file in `dir`; extra TOML lines can be appended.
inline std::string write_straight_scenario(const ScratchDir& dir, const std::string& extra = "",
                                           int vehicles = 0) {
  write_text(
      dir.file("straight.nod.xml"),
      "<nodes><node id=\"a\" x=\"0\" y=\"0\"/><node id=\"b\" x=\"1000\" y=\"0\"/></nodes>\n");
  write_text(dir.file("straight.edg.xml"),
             "<edges><edge id=\"fwd\" from=\"a\" to=\"b\" numLanes=\"1\" speed=\"20\"/>"
             "<edge id=\"back\" from=\"b\" to=\"a\" numLanes=\"1\" speed=\"20\"/></edges>\n");
  write_text(dir.file("straight.toml"),
             "name = \"straight\"\n[network]\nnodes = \"straight.nod.xml\"\nedges = "
             "\"straight.edg.xml\"\n[traffic]\nvehicles = " +
                 std::to_string(vehicles) +
                 "\n[ego]\nroute = [\"fwd\"]\ntarget_speed_mps = 10\n[episode]\nlength_m = 300\n" +
                 extra);
  return dir.file("straight.toml");
}

}  // namespace alvinn::drive::testing
