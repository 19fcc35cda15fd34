#pragma once
// The alvinn executable that the command tests run: this build's tools/alvinn, or the one
// named by $ALVINN_TEST_BINARY, so that the same tests can be run against another build (to
// see a regression test fail on the program from before its fix); and the command lines
// they write with DIR for their folder.

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace alvinn::testing {

inline std::string alvinn_binary() {
  const char* other = std::getenv("ALVINN_TEST_BINARY");
  return other && *other ? std::string(other) : std::string(ALVINN_BINARY_DIR) + "/tools/alvinn";
}

// What a shell command printed (stdout and stderr) and its exit code (-1 when it did not exit).
struct CommandResult {
  int code = -1;
  std::string output;
};
inline CommandResult run_command(const std::string& cmd_line) {
  FILE* pipe = ::popen((cmd_line + " 2>&1").c_str(), "r");
  CommandResult r;
  char buf[4096];
  while (pipe && std::fgets(buf, sizeof buf, pipe)) r.output += buf;
  const int st = pipe ? ::pclose(pipe) : -1;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// `text` with every "DIR" replaced by `dir`.
inline std::string in_dir(std::string text, const std::filesystem::path& dir) {
  for (auto at = text.find("DIR"); at != std::string::npos; at = text.find("DIR", at))
    text.replace(at, 3, dir.string());
  return text;
}

// The staging folder `alvinn drive --out RUN` (process `pid`) writes into: the temporary
// naming of common/text_file.h, RUN.tmp-PID or, for a dotted RUN (a.v2), a.tmp-PID.v2.
inline std::filesystem::path staging_folder(const std::filesystem::path& run, long pid) {
  const std::string stem = run.stem().string();
  return run.parent_path() /
         (stem.empty() ? run.filename().string() + ".tmp-" + std::to_string(pid)
                       : stem + ".tmp-" + std::to_string(pid) + run.extension().string());
}

}  // namespace alvinn::testing
