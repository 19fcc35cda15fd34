// Our episode files must be readable without our code: Debian's h5py checks what C++
// wrote (tests/datasets/check_episode.py).

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "datasets/episode_file.h"
#include "tests/datasets/test_util.h"

namespace alvinn::datasets {
namespace {

TEST(EpisodeFileH5py, PythonReadsFramesAndLabels) {
  testing::TempDir dir;
  const Episode e = testing::make_episode(120);
  const auto p = dir.path() / "e.h5";
  write_episode_file(p, e);
  // The script recomputes the synthetic contents itself and compares.
  const std::string cmd = std::string("/usr/bin/python3 ") + ALVINN_SOURCE_DIR +
                          "/tests/datasets/check_episode.py " + p.string() + " 120 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe)) out += buf;
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_EQ(out, "OK\n");
}

}  // namespace
}  // namespace alvinn::datasets
