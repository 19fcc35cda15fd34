// Every command that writes a file refuses, before any work, to replace one that is not of
// its own kind (common/output_files.h): a file of the user's under an output's name is left
// as it was, and the error names it. Real commands, real files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/text_file.h"
#include "datasets/episode_file.h"
#include "tests/alvinn_binary.h"
#include "tests/datasets/test_util.h"

namespace {

namespace fs = std::filesystem;

struct Output {
  const char* name;
  std::string command;  // alvinn arguments; DIR is the test's folder
  std::string file;     // the output below DIR that holds the user's file
  std::string kind;     // what the error says it is not
};

using alvinn::testing::in_dir;

class EveryOutputFile : public ::testing::TestWithParam<Output> {};

// Issue 19, item 3: `train --out` (and every other output) replaced any file.
TEST_P(EveryOutputFile, RefusesToReplaceAFileOfAnotherKindBeforeAnyWork) {
  const Output& o = GetParam();
  char tmpl[] = "/tmp/alvinn-outputs-XXXXXX";
  const fs::path dir = mkdtemp(tmpl);
  alvinn::datasets::write_episode_file(dir / "episode.h5",
                                       alvinn::datasets::testing::make_episode(8));
  const fs::path file = dir / o.file;
  fs::create_directories(file.parent_path());
  std::ofstream(file) << "the user's own notes\n";
  const std::string cmd =
      in_dir(alvinn::testing::alvinn_binary() + " " + o.command + " > DIR/log 2>&1", dir);
  const int rc = std::system(cmd.c_str());
  const std::string log = alvinn::read_text_file(dir / "log");
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 1) << o.name << ": " << log;
  EXPECT_NE(log.find(file.string()), std::string::npos) << o.name << ": " << log;
  EXPECT_NE(log.find("is not a " + o.kind), std::string::npos) << o.name << ": " << log;
  EXPECT_EQ(alvinn::read_text_file(file), "the user's own notes\n") << o.name;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

INSTANTIATE_TEST_SUITE_P(
    Outputs, EveryOutputFile,
    ::testing::Values(
        Output{"train", "train --synthetic 200 --epochs 1 --out DIR/m.alv", "m.alv", "model file"},
        Output{"train_demo", "train --demo --synthetic 200 --epochs 1 --out DIR/demo",
               "demo/cnn.alv", "model file"},
        Output{"bench", "bench --suite test-tiny --out DIR/r.json", "r.json", "results file"},
        Output{"video", "video DIR/episode.h5 -o DIR/v.mp4", "v.mp4", "video file"},
        Output{"contact_sheet", "video DIR/episode.h5 --contact-sheet DIR/s.png", "s.png",
               "PNG image"},
        Output{"png_sequence", "video DIR/episode.h5 --png-dir DIR/frames",
               "frames/frame_000000.png", "PNG image"},
        Output{"render", "render --time 1 --out DIR/view", "view_bev.png", "PNG image"},
        Output{"drive_video", "drive --length-m 30 --video DIR/d.mp4 --out DIR/run", "d.mp4",
               "video file"},
        Output{"leaderboard", "leaderboard --suite test-tiny DIR/none.json --out DIR/board",
               "board/index.html", "leaderboard page"}),
    [](const ::testing::TestParamInfo<Output>& info) { return std::string(info.param.name); });

}  // namespace
