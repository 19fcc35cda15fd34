// Minari exports (datasets/minari_export.h): written from real dataset folders, read back by
// Debian's h5py alone (tests/datasets/check_minari.py) and compared with the source episodes.

#include "datasets/minari_export.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "common/error.h"
#include "common/text_file.h"
#include "datasets/manifest.h"
#include "tests/datasets/test_util.h"

namespace alvinn::datasets {
namespace {

namespace fs = std::filesystem;

// Runs check_minari.py; returns its output (EXPECTs exit 0 when `ok`).
std::string python_check(const fs::path& out, const char* actions,
                         const std::vector<fs::path>& sources) {
  std::string cmd = "/usr/bin/python3 ";
  cmd.append(ALVINN_SOURCE_DIR).append("/tests/datasets/check_minari.py ");
  cmd.append(out.string()).append(" ").append(actions);
  for (const auto& s : sources) cmd.append(" ").append(s.string());
  cmd.append(" 2>&1");
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return "popen failed";
  std::string text;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe)) text += buf;
  const int status = ::pclose(pipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) text += " (exit status)";
  return text;
}

class MinariExport : public ::testing::Test {
 protected:
  void SetUp() override {
    a_ = dir_.path() / "a";
    b_ = dir_.path() / "b";
    out_ = dir_.path() / "out";
    {
      DatasetWriter w(a_);
      w.add(testing::make_episode(40, 3));
      w.add(testing::make_episode(1, 4, false));  // too short for a transition: skipped
      w.add(testing::make_episode(25, 5, false));
    }
    DatasetWriter w(b_);
    Episode e = testing::make_episode(30, 6);
    for (double& k : e.driver_curvature_per_m) k *= -0.5;  // learner-driven: differs from labels
    w.add(e);
    fs::create_directories(out_);
  }
  testing::TempDir dir_;
  fs::path a_, b_, out_;
};

TEST_F(MinariExport, H5pyReadsEveryEpisodeAsTheSourceHasIt) {
  const MinariSummary s = export_minari({a_, b_}, out_, MinariOptions{});
  EXPECT_EQ(s.episodes, 3u);
  EXPECT_EQ(s.skipped, 1u);
  EXPECT_EQ(s.transitions, 39u + 24u + 29u);
  EXPECT_EQ(python_check(out_, "driver", {a_, b_}), "OK\n");
}

TEST_F(MinariExport, ExpertActionsAreTheLabels) {
  MinariOptions o;
  o.actions = MinariActions::kExpert;
  o.dataset_id = "alvinn/oval-expert-v1";
  export_minari({b_}, out_, o);
  EXPECT_EQ(python_check(out_, "expert", {b_}), "OK\n");
  const auto meta = nlohmann::json::parse(read_text_file(out_ / "data" / "metadata.json"));
  EXPECT_EQ(meta["dataset_id"], "alvinn/oval-expert-v1");
  // The checker itself must notice the other kind of actions (here they differ).
  EXPECT_NE(python_check(out_, "driver", {b_}), "OK\n");
}

TEST_F(MinariExport, ProgressCountsEveryCountedEpisode) {
  std::vector<std::size_t> seen;
  export_minari({a_}, out_, MinariOptions{}, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 3u);
    seen.push_back(done);
  });
  EXPECT_EQ(seen, (std::vector<std::size_t>{1, 2, 3}));
}

TEST_F(MinariExport, MixedFrameSizesAreRefusedNamingTheFile) {
  Episode wide = testing::make_episode(10, 7, false);
  wide.cols = 16;
  wide.frames.resize(wide.steps() * wide.frame_bytes());
  ManifestEntry entry;
  {
    DatasetWriter w(b_);
    entry = w.add(wide);
  }
  try {
    export_minari({a_, b_}, out_, MinariOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(entry.file), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("observation space"), std::string::npos) << e.what();
  }
}

TEST_F(MinariExport, ADamagedSourceFileIsRefusedByItsManifest) {
  const Manifest m = read_manifest(a_);
  {
    std::FILE* f = std::fopen((a_ / m.episodes[0].file).c_str(), "r+b");
    ASSERT_NE(f, nullptr);
    std::fseek(f, 600, SEEK_SET);
    std::fputc(0x5a, f);
    std::fclose(f);
  }
  EXPECT_THROW(export_minari({a_}, out_, MinariOptions{}), Error);
  EXPECT_FALSE(fs::exists(out_ / "data" / "metadata.json"));
}

TEST_F(MinariExport, AnEmptyDatasetIsAnError) {
  const fs::path empty = dir_.path() / "empty";
  { DatasetWriter w(empty); }
  EXPECT_THROW(export_minari({empty}, out_, MinariOptions{}), Error);
}

}  // namespace
}  // namespace alvinn::datasets
