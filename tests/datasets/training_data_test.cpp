#include "datasets/training_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>

#include "common/error.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "tests/datasets/test_util.h"

namespace alvinn::datasets {
namespace {

namespace fs = std::filesystem;
using testing::make_episode;
using testing::TempDir;

// Two folders (two DAgger iterations) of `per_dir` episodes each, 30 steps per episode.
std::vector<fs::path> make_run(const fs::path& root, int per_dir) {
  std::vector<fs::path> dirs = {root / "iter_0", root / "iter_1"};
  for (const auto& d : dirs) {
    DatasetWriter w(d);
    for (int i = 0; i < per_dir; ++i) w.add(make_episode(30, uint64_t(i * 11)));
  }
  return dirs;
}

TEST(TrainingSet, SplitIsByEpisodeNeverByFrame) {
  TempDir dir;
  const auto dirs = make_run(dir.path(), 6);
  TrainingOptions o;
  o.validation_fraction = 0.3;
  const TrainingData d = load_training_data(dirs, o);
  ASSERT_EQ(d.episodes.size(), 12u);
  EXPECT_EQ(d.train.size() + d.validation.size(), 12u * 30);
  EXPECT_GT(d.validation.size(), 0u);
  EXPECT_GT(d.train.size(), 0u);
  std::set<int32_t> train_eps(d.train.episode.begin(), d.train.episode.end());
  for (int32_t e : d.validation.episode) {
    EXPECT_EQ(train_eps.count(e), 0u);
    EXPECT_TRUE(d.episode_is_validation[size_t(e)]);
  }
  EXPECT_EQ(d.train.size() % 30, 0u);
}

TEST(TrainingSet, SplitIsSeededAndStableAsDataGrows) {
  TempDir dir;
  // Enough episodes that neither side is empty by chance (no fix-up, see the header).
  auto dirs = make_run(dir.path(), 10);
  TrainingOptions o;
  o.validation_fraction = 0.4;
  const TrainingData a = load_training_data({dirs[0]}, o);
  const TrainingData b = load_training_data(dirs, o);
  for (size_t i = 0; i < a.episodes.size(); ++i) {
    EXPECT_EQ(a.episodes[i], b.episodes[i]);
    EXPECT_EQ(a.episode_is_validation[i], b.episode_is_validation[i]);
  }
  bool differs = false;
  for (uint64_t seed = 2; seed < 12 && !differs; ++seed) {
    o.split_seed = seed;
    differs = load_training_data(dirs, o).episode_is_validation != b.episode_is_validation;
  }
  EXPECT_TRUE(differs);
}

TEST(TrainingSet, FramesAndLabelsMatchTheEpisodes) {
  TempDir dir;
  DatasetWriter w(dir.path() / "d");
  const Episode e = make_episode(30, 4);
  w.add(e);
  TrainingOptions o;
  o.validation_fraction = 0;
  const TrainingData d = load_training_data({dir.path() / "d"}, o);
  ASSERT_EQ(d.train.size(), 30u);
  EXPECT_EQ(d.train.frame_bytes(), 960u);
  EXPECT_EQ(0, std::memcmp(d.train.frame(17), e.frame(17), 960));
  EXPECT_EQ(d.train.curvature_per_m[17], e.expert_curvature_per_m[17]);
  EXPECT_EQ(d.train.bin[17], e.expert_bin[17]);
  EXPECT_EQ(d.bins.count, 30);
}

TEST(TrainingSet, RecoveryViewsAndMirrorsAreAdded) {
  TempDir dir;
  DatasetWriter w(dir.path() / "d");
  const Episode e = make_episode(30, 4);
  w.add(e);
  TrainingOptions o;
  o.validation_fraction = 0;
  o.include_recovery = true;
  o.mirror = true;
  const TrainingData d = load_training_data({dir.path() / "d"}, o);
  ASSERT_EQ(d.train.size(), 2u * (30 + 3));
  // Sample 1 is the mirror of step 0: columns reversed, label negated, bin mirrored.
  EXPECT_EQ(d.train.frame(1)[5 * 32 + 0], e.frame(0)[5 * 32 + 31]);
  EXPECT_EQ(d.train.curvature_per_m[1], -e.expert_curvature_per_m[0]);
  EXPECT_EQ(d.train.bin[1], 29 - e.expert_bin[0]);
  EXPECT_NEAR(d.train.mean_curvature_per_m(), 0.0, 1e-12);
  EXPECT_EQ(d.train.curvature_per_m[60], e.recovery.expert_curvature_per_m[0]);
}

TEST(TrainingSet, InverseFrequencyBalancingEqualisesBins) {
  TempDir dir;
  DatasetWriter w(dir.path() / "d");
  Episode e = make_episode(0, 1, false);
  std::vector<uint8_t> frame(e.frame_bytes(), 1);
  for (int i = 0; i < 100; ++i) {
    Step s;
    s.expert_bin = i < 90 ? 15 : 3;  // 90% straight, 10% one curve
    s.expert_curvature_per_m = i < 90 ? 0.0 : -0.08;
    e.append(s, frame);
  }
  w.add(e);
  TrainingOptions o;
  o.validation_fraction = 0;
  o.balance = Balance::kInverseBinFrequency;
  const TrainingData d = load_training_data({dir.path() / "d"}, o);
  double straight = 0, curve = 0, total = 0;
  for (size_t i = 0; i < d.train.size(); ++i) {
    (d.train.bin[i] == 15 ? straight : curve) += d.train.weight[i];
    total += d.train.weight[i];
  }
  EXPECT_NEAR(total / double(d.train.size()), 1.0, 1e-5);
  EXPECT_NEAR(straight, curve, 1e-3);
  const auto order = weighted_order(d.train, 5);
  const auto curves =
      std::count_if(order.begin(), order.end(), [&](size_t i) { return d.train.bin[i] == 3; });
  EXPECT_GT(curves, 30);
  EXPECT_LT(curves, 70);
}

TEST(TrainingSet, CommandBalancingGivesEveryCommandTheSameWeight) {
  TempDir dir;
  DatasetWriter w(dir.path() / "d");
  Episode e = make_episode(0, 1, false);
  std::vector<uint8_t> frame(e.frame_bytes(), 1);
  for (int i = 0; i < 100; ++i) {
    Step s;
    // 80 % follow-lane, 15 % turn left, 5 % change lane right; the bins repeat across them.
    s.command = i < 80 ? kCommandFollowLane : i < 95 ? kCommandLeft : kCommandChangeRight;
    s.expert_bin = i % 2 ? 15 : 14;
    e.append(s, frame);
  }
  w.add(e);
  TrainingOptions o;
  o.validation_fraction = 0;
  o.mirror = true;  // a mirrored left turn is a right turn: five commands present
  const TrainingData plain = load_training_data({dir.path() / "d"}, o);
  o.balance_commands = true;
  const TrainingData d = load_training_data({dir.path() / "d"}, o);
  ASSERT_EQ(d.train.size(), 200u);
  double by[kCommandCount] = {}, total = 0;
  for (size_t i = 0; i < d.train.size(); ++i) {
    by[d.train.command[i]] += d.train.weight[i];
    total += d.train.weight[i];
    EXPECT_EQ(plain.train.weight[i], 1.0f);
  }
  EXPECT_NEAR(total / double(d.train.size()), 1.0, 1e-5);
  for (uint8_t c : {kCommandFollowLane, kCommandLeft, kCommandRight, kCommandChangeLeft,
                    kCommandChangeRight}) {
    EXPECT_NEAR(by[c], total / 5, 1e-3 * total) << int(c);
  }
  EXPECT_EQ(by[kCommandStraight], 0.0);
}

TEST(TrainingSet, TurnFramesCanBeLeftOutOfTheMirroredCopies) {
  TempDir dir;
  DatasetWriter w(dir.path() / "d");
  Episode e = make_episode(0, 1, false);
  std::vector<uint8_t> frame(e.frame_bytes(), 1);
  for (int i = 0; i < 40; ++i) {
    Step s;
    // 20 follow-lane, 10 turn right (a tight turn: bin 3), 5 straight, 5 change lane left.
    s.command = i < 20   ? kCommandFollowLane
                : i < 30 ? kCommandRight
                : i < 35 ? kCommandStraight
                         : kCommandChangeLeft;
    s.expert_bin = s.command == kCommandRight ? 3 : 15;
    s.expert_curvature_per_m = s.command == kCommandRight ? -0.15 : 0.0;
    e.append(s, frame);
  }
  w.add(e);
  TrainingOptions o;
  o.validation_fraction = 0;
  o.mirror = true;
  const TrainingData all = load_training_data({dir.path() / "d"}, o);
  EXPECT_EQ(all.train.size(), 80u);
  EXPECT_EQ(std::count(all.train.command.begin(), all.train.command.end(), kCommandLeft), 10);
  o.mirror_turns = false;
  const TrainingData d = load_training_data({dir.path() / "d"}, o);
  EXPECT_EQ(d.train.size(), 70u);  // every frame, and the mirror of each but the turns
  EXPECT_EQ(std::count(d.train.command.begin(), d.train.command.end(), kCommandLeft), 0);
  EXPECT_EQ(std::count(d.train.command.begin(), d.train.command.end(), kCommandRight), 10);
  EXPECT_EQ(std::count(d.train.command.begin(), d.train.command.end(), kCommandChangeRight), 5);
  for (size_t i = 0; i < d.train.size(); ++i) {
    if (d.train.command[i] == kCommandRight) {
      EXPECT_DOUBLE_EQ(d.train.curvature_per_m[i], -0.15);
    }
  }
}

TEST(TrainingSet, MismatchedGeometryOrCorruptEpisodeNamesTheFile) {
  TempDir dir;
  DatasetWriter w(dir.path() / "d");
  w.add(make_episode(10));
  Episode other = make_episode(0, 1, false);
  other.channels = 3;
  other.append(Step{}, std::vector<uint8_t>(other.frame_bytes()));
  w.add(other);
  try {
    load_training_data({dir.path() / "d"}, {});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode_000001.h5: frame geometry differs"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(load_training_data({dir.path() / "missing"}, {}), Error);
}

// The message of loading `dir` for training ("" when it loads).
std::string load_error(const fs::path& dir) {
  try {
    load_training_data({dir}, TrainingOptions{});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Replaces the manifest's text (as written) by `edit` of it.
template <class F>
void edit_manifest(const fs::path& dir, F&& edit) {
  std::ifstream in(dir / "manifest.json", std::ios::binary);
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  in.close();
  edit(text);
  std::ofstream(dir / "manifest.json", std::ios::binary | std::ios::trunc) << text;
}

// The 8 bytes of `v` replaced by those of `by` wherever they appear in `file`; how often.
int replace_double(const fs::path& file, double v, double by) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  in.close();
  const std::string from(reinterpret_cast<const char*>(&v), 8),
      to(reinterpret_cast<const char*>(&by), 8);
  int n = 0;
  for (auto at = bytes.find(from); at != std::string::npos; at = bytes.find(from, at + 8), ++n)
    bytes.replace(at, 8, to);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  return n;
}

// Issue 19, item 5: a dataset's manifest was trusted as it stood (verify_hashes defaulted to
// false and nothing set it): a flipped label, a wrong hash, wrong byte counts, negative step
// counts and an entry listed four times were all trained on. Every one is an error naming
// the file now.
TEST(TrainingSet, ManifestHashesCountsAndLabelsAreCheckedOnLoad) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "data";
  {
    DatasetWriter w(dir);
    w.add(make_episode(30, 1));
    w.add(make_episode(30, 2));
  }
  ASSERT_EQ(load_error(dir), "");
  const Manifest good = read_manifest(dir);
  const std::string file0 = good.episodes[0].file;
  const auto with_manifest = [&](const Manifest& m, const char* what) {
    write_manifest(dir, m);
    const std::string e = load_error(dir);
    EXPECT_NE(e.find(dir.string()), std::string::npos) << what << ": " << e;
    write_manifest(dir, good);
    return e;
  };

  Manifest m = good;
  m.episodes[0].fnv1a64 = "0123456789abcdef";
  EXPECT_NE(with_manifest(m, "hash").find("hash"), std::string::npos);
  m = good;
  m.episodes[1].bytes += 1;
  EXPECT_NE(with_manifest(m, "bytes").find("bytes"), std::string::npos);
  m = good;
  m.episodes[0].steps = 29;
  EXPECT_NE(with_manifest(m, "steps").find("steps"), std::string::npos);
  m = good;
  for (int i = 0; i < 3; ++i) m.episodes.push_back(good.episodes[0]);
  EXPECT_NE(with_manifest(m, "duplicates").find(file0), std::string::npos);

  edit_manifest(dir,
                [](std::string& t) { t.replace(t.find("\"steps\": 30"), 11, "\"steps\": -5"); });
  const std::string negative = load_error(dir);
  EXPECT_NE(negative.find("manifest.json"), std::string::npos) << negative;
  EXPECT_NE(negative.find("steps"), std::string::npos) << negative;
  write_manifest(dir, good);

  // A label flipped in the file: first caught by the hash, and with the manifest rewritten to
  // match the flipped file, by the label's range.
  const Episode e = read_episode_file(dir / file0);
  ASSERT_EQ(replace_double(dir / file0, e.expert_curvature_per_m[5], -1.7e303), 1);
  EXPECT_NE(load_error(dir).find("hash"), std::string::npos);
  m = good;
  m.episodes[0].fnv1a64 = file_hash_text(dir / file0);
  write_manifest(dir, m);
  const std::string label = load_error(dir);
  EXPECT_NE(label.find(file0), std::string::npos) << label;
  EXPECT_NE(label.find("expert_curvature_per_m[5]"), std::string::npos) << label;
}

TEST(TrainingSet, AMirroredCopySwapsTurnsAndLaneChanges) {
  EXPECT_EQ(mirrored_command(kCommandLeft), kCommandRight);
  EXPECT_EQ(mirrored_command(kCommandRight), kCommandLeft);
  EXPECT_EQ(mirrored_command(kCommandChangeLeft), kCommandChangeRight);
  EXPECT_EQ(mirrored_command(kCommandChangeRight), kCommandChangeLeft);
  EXPECT_EQ(mirrored_command(kCommandFollowLane), kCommandFollowLane);
  EXPECT_EQ(mirrored_command(kCommandStraight), kCommandStraight);
}

}  // namespace
}  // namespace alvinn::datasets
