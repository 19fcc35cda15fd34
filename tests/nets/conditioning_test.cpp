// The conditioning input (nets/conditioning.h): hand-computed forward values of both
// layers, finite-difference gradients of networks with them on every kernel backend,
// architecture text (built-ins with K= and B=, errors), the model file (version 3 round
// trip; files of version 2 written by main load and compute what they did), and a
// network trained on a small synthetic set that turns the way its category says.
#include "nets/conditioning.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "nets/acting.h"
#include "nets/arch.h"
#include "nets/losses.h"
#include "nets/model.h"
#include "nets/model_file.h"
#include "nets/trainer.h"
#include "tests/nets/backends.h"
#include "tests/nets/tolerances.h"

#ifndef ALVINN_SOURCE_DIR
#error "ALVINN_SOURCE_DIR must name the source tree (tests/data)"
#endif

namespace alvinn::nets {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ConditionConcat, AppendsTheOneHotOfEachSample) {
  const ConditionConcat layer({2, 1, 2}, 3);
  EXPECT_EQ(layer.output_shape().size(), 7);
  EXPECT_EQ(layer.describe(), "cond 3");
  Tensor x(2, {2, 1, 2}), y(2, layer.output_shape()), dy(2, layer.output_shape()), dx(2, {2, 1, 2});
  for (std::size_t i = 0; i < x.size(); ++i) x.data()[i] = float(i + 1);
  const std::int32_t cats[2] = {2, 0};
  StandaloneLayer s(layer, 2);
  s.set_condition(cats);
  s.forward(x, y);
  const std::vector<float> want = {1, 2, 3, 4, 0, 0, 1, 5, 6, 7, 8, 1, 0, 0};
  ASSERT_EQ(y.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(y.data()[i], want[i]) << i;
  for (std::size_t i = 0; i < dy.size(); ++i) dy.data()[i] = float(10 + i);
  s.backward(x, y, dy, &dx);
  const std::vector<float> want_dx = {10, 11, 12, 13, 17, 18, 19, 20};
  for (std::size_t i = 0; i < want_dx.size(); ++i) EXPECT_EQ(dx.data()[i], want_dx[i]) << i;
  // A category out of range appends no one (the policies check theirs).
  const std::int32_t bad[2] = {3, -1};
  s.set_condition(bad);
  s.forward(x, y);
  for (int k = 4; k < 7; ++k) EXPECT_EQ(y.data()[k], 0.0f);
}

TEST(ConditionSelect, PassesOnTheCategorysBlockOnly) {
  const ConditionSelect layer({6, 1, 1}, 3);
  EXPECT_EQ(layer.output_shape().size(), 2);
  EXPECT_EQ(layer.describe(), "select 3");
  Tensor x(2, {6, 1, 1}), y(2, layer.output_shape()), dy(2, layer.output_shape()), dx(2, {6, 1, 1});
  for (std::size_t i = 0; i < x.size(); ++i) x.data()[i] = float(i);
  const std::int32_t cats[2] = {1, 2};
  StandaloneLayer s(layer, 2);
  s.set_condition(cats);
  s.forward(x, y);
  EXPECT_EQ(y.data()[0], 2.0f);
  EXPECT_EQ(y.data()[1], 3.0f);
  EXPECT_EQ(y.data()[2], 10.0f);
  EXPECT_EQ(y.data()[3], 11.0f);
  dy.data()[0] = 1, dy.data()[1] = 2, dy.data()[2] = 3, dy.data()[3] = 4;
  s.backward(x, y, dy, &dx);
  const std::vector<float> want = {0, 0, 1, 2, 0, 0, 0, 0, 0, 0, 3, 4};
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(dx.data()[i], want[i]) << i;
}

class ConditionedBackend : public ::testing::TestWithParam<Isa> {};

// Cross-entropy of a conditioned network: analytic parameter gradients against central
// differences, for each form, on the backend under test.
void check_network_gradients(const std::string& arch, Isa isa) {
  Network net = build_network(arch, "test");
  ASSERT_EQ(net.condition_categories(), 4);
  net.init(5);
  // Biases off zero so that every parameter matters.
  for (float& p : net.params())
    if (p == 0.0f) p = 0.05f;
  const int n = 4;
  Workspace ws;
  ws.prepare(net, n, Compute(isa));
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  ws.input().set_batch(n);
  for (auto& v : ws.input().span()) v = u(rng);
  for (int s = 0; s < n; ++s) ws.condition()[s] = (s * 3 + 1) % 4;  // 1, 0, 3, 2
  const int units = net.output_shape().size();
  std::vector<float> t(static_cast<std::size_t>(n) * units);
  for (int s = 0; s < n; ++s)
    for (int k = 0; k < units; ++k) t[s * units + k] = k == s % units ? 0.7f : 0.3f / (units - 1);
  net.forward(ws);
  softmax_cross_entropy(ws.output(), t.data(), &ws.output_grad());
  net.backward(ws);
  const std::vector<float> grads(ws.param_grads().begin(), ws.param_grads().end());
  auto params = net.params();
  const float h = testing::kFdStep;
  int checked = 0, nonzero = 0;
  for (std::size_t i = 0; i < params.size(); ++i) {
    const float keep = params[i];
    params[i] = keep + h;
    net.forward(ws);
    const double plus = softmax_cross_entropy(ws.output(), t.data(), nullptr);
    params[i] = keep - h;
    net.forward(ws);
    const double minus = softmax_cross_entropy(ws.output(), t.data(), nullptr);
    params[i] = keep;
    const double numeric = (plus - minus) / (2 * h);
    EXPECT_LE(std::abs(grads[i] - numeric) / std::max(1e-2, std::abs(grads[i]) + std::abs(numeric)),
              testing::kFdRelTol)
        << arch << " param " << i;
    ++checked;
    nonzero += grads[i] != 0.0f;
  }
  EXPECT_GT(nonzero, checked / 4) << arch;
}

TEST_P(ConditionedBackend, ConcatenatedFormGradientsMatchFiniteDifferences) {
  check_network_gradients("in 2x5x6 | conv 3x3 3 s1 p1 tanh | flatten | cond 4 | fc 5 tanh | fc 3",
                          GetParam());
}

TEST_P(ConditionedBackend, BranchedFormGradientsMatchFiniteDifferences) {
  check_network_gradients(
      "in 2x5x6 | conv 3x3 3 s1 p1 tanh | flatten | fc 5 tanh | fc 12 | select 4", GetParam());
}

TEST_P(ConditionedBackend, TheAlvinnMlpWithTheCommandGradientsMatch) {
  check_network_gradients("in 1x4x5 | cond 4 | fc 5 sigmoid | fc 3", GetParam());
}

TEST_P(ConditionedBackend, BranchedLossReachesOnlyTheActiveHead) {
  Network net = build_network("in 1x3x3 | fc 4 tanh | fc 8 | select 4", "test");
  net.init(2);
  Workspace ws;
  ws.prepare(net, 1, Compute(GetParam()));
  ws.input().set_batch(1);
  for (auto& v : ws.input().span()) v = 0.3f;
  ws.condition()[0] = 2;
  net.forward(ws);
  const std::vector<float> t = {0.2f, 0.8f};
  softmax_cross_entropy(ws.output(), t.data(), &ws.output_grad());
  net.backward(ws);
  // The head layer's weights: 8 rows of 4, then 8 biases; only rows 4 and 5 (head 2) learn.
  const std::size_t first = (9 + 1) * 4;
  const auto g = ws.param_grads().subspan(first);
  for (int row = 0; row < 8; ++row) {
    const bool active = row / 2 == 2;
    double sum = std::abs(g[32 + row]);
    for (int k = 0; k < 4; ++k) sum += std::abs(g[row * 4 + k]);
    if (active)
      EXPECT_GT(sum, 0.0) << row;
    else
      EXPECT_EQ(sum, 0.0) << row;
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ConditionedBackend, ::testing::ValuesIn(testing::test_isas()),
                         testing::isa_param_name);

TEST(ConditionArch, BuiltinsTakeTheCommandBothWays) {
  EXPECT_EQ(expand_architecture("mlp:K=4", "t"), "in 1x30x32 | cond 4 | fc 5 sigmoid | fc 30");
  EXPECT_EQ(expand_architecture("mlp:B=4", "t"), "in 1x30x32 | fc 5 sigmoid | fc 120 | select 4");
  EXPECT_EQ(expand_architecture("cnn:K=4", "t"),
            "in 1x30x32 | conv 5x5 24 s2 relu | conv 5x5 36 s2 relu | conv 3x3 48 relu | "
            "flatten | cond 4 | fc 100 relu | fc 30");
  EXPECT_EQ(expand_architecture("cnn:B=4", "t"),
            "in 1x30x32 | conv 5x5 24 s2 relu | conv 5x5 36 s2 relu | conv 3x3 48 relu | "
            "flatten | fc 100 relu | fc 120 | select 4");
  // The defaults are what they were.
  EXPECT_EQ(expand_architecture("cnn", "t").find("cond"), std::string::npos);
  EXPECT_EQ(build_network("cnn", "t").condition_categories(), 0);
  EXPECT_EQ(build_network("cnn:K=4", "t").condition_categories(), 4);
  EXPECT_EQ(build_network("cnn:B=4", "t").output_shape().size(), 30);
  EXPECT_EQ(build_network("cnn:K=4", "t").param_count(),
            build_network("cnn", "t").param_count() + 400);
}

TEST(ConditionArch, BadStagesAreOneClearError) {
  EXPECT_NE(error_of([] {
              build_network("in 1x2x2 | fc 5 | select 4", "a.txt");
            }).find("not a multiple of 4"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              build_network("in 1x2x2 | cond 4 | fc 6 | select 3", "a.txt");
            }).find("same category count"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              build_network("in 1x2x2 | cond 0 | fc 6", "a.txt");
            }).find("category count in 1..64"),
            std::string::npos);
  EXPECT_NE(error_of([] { expand_architecture("cnn:K=4,B=3", "a.txt"); }).find("same number"),
            std::string::npos);
}

std::filesystem::path temp_file(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("alvinn-conditioning-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

TEST(ConditionModelFile, RoundTripKeepsTheCommandInput) {
  for (const char* arch : {"mlp:K=4", "cnn:B=4"}) {
    Model m = make_model(arch, HeadKind::kBins, BinLayout{}, InputSpec{}, 3, "t");
    const auto path = temp_file(std::string(arch).substr(0, 3) + ".alv");
    save_model(m, path);
    std::ifstream in(path, std::ios::binary);
    char head[12];
    in.read(head, 12);
    std::uint32_t version = 0;
    std::memcpy(&version, head + 8, 4);
    EXPECT_EQ(version, kModelFormatVersion);
    EXPECT_GE(version, kModelVersionConditioning);
    const Model l = load_model(path);
    EXPECT_EQ(l.architecture, m.architecture);
    EXPECT_EQ(l.net.condition_categories(), 4);
    ASSERT_EQ(l.net.param_count(), m.net.param_count());
    for (std::size_t i = 0; i < l.net.param_count(); ++i)
      ASSERT_EQ(l.net.params()[i], m.net.params()[i]);
  }
}

TEST(ConditionModelFile, AnOlderVersionWithConditioningIsRefused) {
  Model m = make_model("mlp:K=4", HeadKind::kBins, BinLayout{}, InputSpec{}, 3, "t");
  std::vector<std::uint8_t> bytes = serialize_model(m);
  // Written as the newest version: take out the field version 2 does not have (the bin warp
  // knee at offset 28, model_file.h) so that the file is a version 2 layout.
  static_assert(kModelFormatVersion == kModelVersionBinWarp);
  bytes.erase(bytes.begin() + 28, bytes.begin() + 32);
  const std::uint32_t two = 2;
  std::memcpy(bytes.data() + 8, &two, 4);
  // The checksum covers the version: recompute it so that only the version is wrong.
  const std::uint64_t sum = fnv1a64(std::span<const std::uint8_t>(bytes.data(), bytes.size() - 8));
  std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  // Version 2 has the per-pixel count field like version 3: the file parses up to the check.
  EXPECT_NE(error_of([&] { parse_model(bytes, "old.alv"); }).find("need version 3"),
            std::string::npos);
}

// Model files written by main's code (format version 2, tests/data/models, made by
// make_main_v2_models.cpp.txt) load and compute the outputs main computed for the same
// frames.
TEST(ConditionModelFile, MainsVersionTwoFilesComputeWhatTheyDid) {
  const std::filesystem::path dir = std::filesystem::path(ALVINN_SOURCE_DIR) / "tests/data/models";
  for (const char* arch : {"mlp", "cnn"}) {
    const Model m = load_model(dir / ("main-v2-" + std::string(arch) + ".alv"));
    EXPECT_EQ(m.net.condition_categories(), 0);
    std::ifstream want_file(dir / ("main-v2-" + std::string(arch) + ".outputs.txt"));
    ASSERT_TRUE(want_file.good());
    const int n = 4, frame = 30 * 32, units = m.net.output_shape().size();
    std::vector<std::uint8_t> frames(n * frame);
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < frame; ++i)
        frames[k * frame + i] = std::uint8_t((i * 37 + k * 101 + (i / 32) * 11) % 256);
    Workspace ws;
    ws.prepare(m.net, n);
    normalise_frames(m.input, frames.data(), n, ws.input());
    m.net.forward(ws);
    for (int k = 0; k < n * units; ++k) {
      float want = 0;
      want_file >> want;
      // Another CPU may run another backend: the same sums in another order.
      EXPECT_NEAR(ws.output().data()[k], want, 1e-5f * std::max(1.0f, std::abs(want)))
          << arch << " output " << k;
    }
    for (int k = 0; k < n; ++k) {
      float want = 0;
      want_file >> want;
      const std::span<const float> o(ws.output().data() + k * units, units);
      EXPECT_NEAR(decode_curvature(m.head, m.bins, o), want, 1e-6f) << arch << " frame " << k;
    }
  }
}

// Frames that say nothing (noise); the label is the category's: a network can only get it
// right by reading the category.
InMemoryTrainingSet category_set(int samples, std::uint64_t seed) {
  InMemoryTrainingSet set({1, 30, 32});
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(960);
  const float label[4] = {0.0f, 0.02f, -0.02f, 0.0f};
  for (int i = 0; i < samples; ++i) {
    for (auto& p : f) p = static_cast<std::uint8_t>(100 + rng() % 56);
    const int c = static_cast<int>(rng() % 4);
    set.add(f.data(), label[c], 1.0f, c);
  }
  return set;
}

TEST(ConditionTraining, ANetworkTurnsTheWayItsCategorySays) {
  const InMemoryTrainingSet train_set = category_set(512, 1), val = category_set(128, 2);
  for (const char* arch : {"mlp:K=4", "cnn:K=4", "cnn:B=4"}) {
    Model m = make_model(arch, HeadKind::kBins, BinLayout{}, InputSpec{}, 7, arch);
    TrainConfig c;
    // The MLP's 5 sigmoid units learn more slowly (and cost little): more epochs.
    c.epochs = std::string(arch).starts_with("mlp") ? 60 : 8;
    c.batch = 32;
    c.optimizer.learning_rate = 3e-3f;
    train(m, train_set, &val, c);
    Workspace ws;
    ws.prepare(m.net, 1);
    std::vector<std::uint8_t> f(960, 128);
    float k[4];
    for (int cat = 0; cat < 4; ++cat) {
      normalise_frames(m.input, f.data(), 1, ws.input());
      ws.condition()[0] = cat;
      m.net.forward(ws);
      k[cat] = decode_curvature(m.head, m.bins, std::span<const float>(ws.output().data(), 30));
    }
    EXPECT_GT(k[1], 0.012f) << arch << ": left";
    EXPECT_LT(k[2], -0.012f) << arch << ": right";
    EXPECT_LT(std::abs(k[0]), 0.006f) << arch << ": follow";
    EXPECT_LT(std::abs(k[3]), 0.006f) << arch << ": straight";
  }
}

// Six categories: the route commands with the lane changes (4 left, 5 right), which steer
// less than the turns.
InMemoryTrainingSet six_category_set(int samples, std::uint64_t seed) {
  InMemoryTrainingSet set({1, 30, 32});
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(960);
  const float label[6] = {0.0f, 0.02f, -0.02f, 0.0f, 0.01f, -0.01f};
  for (int i = 0; i < samples; ++i) {
    for (auto& p : f) p = static_cast<std::uint8_t>(100 + rng() % 56);
    const int c = static_cast<int>(rng() % 6);
    set.add(f.data(), label[c], 1.0f, c);
  }
  return set;
}

TEST(ConditionTraining, ASixCategoryNetworkSteersTheWayItsLaneChangeSays) {
  const InMemoryTrainingSet train_set = six_category_set(768, 1), val = six_category_set(128, 2);
  for (const char* arch : {"mlp:K=6", "mlp:K=6,B=6", "cnn:K=6", "cnn:B=6"}) {
    Model m = make_model(arch, HeadKind::kBins, BinLayout{}, InputSpec{}, 7, arch);
    ASSERT_EQ(m.net.condition_categories(), 6) << arch;
    TrainConfig c;
    c.epochs = std::string(arch).starts_with("mlp") ? 60 : 8;
    c.batch = 32;
    c.optimizer.learning_rate = 3e-3f;
    train(m, train_set, &val, c);
    Workspace ws;
    ws.prepare(m.net, 1);
    std::vector<std::uint8_t> f(960, 128);
    float k[6];
    for (int cat = 0; cat < 6; ++cat) {
      normalise_frames(m.input, f.data(), 1, ws.input());
      ws.condition()[0] = cat;
      m.net.forward(ws);
      k[cat] = decode_curvature(m.head, m.bins, std::span<const float>(ws.output().data(), 30));
    }
    EXPECT_GT(k[4], 0.005f) << arch << ": change left";
    EXPECT_LT(k[5], -0.005f) << arch << ": change right";
    EXPECT_LT(std::abs(k[0]), 0.005f) << arch << ": follow";
    EXPECT_GT(k[1], k[4]) << arch << ": a turn steers more than a lane change";
  }
}

TEST(ConditionTraining, CategoriesTheNetworkDoesNotHaveAreTrainedAsCategoryZero) {
  // A 4-category model on a set with categories 4 and 5 (lane changes, added after it was
  // made) trains exactly as on the same set with those as 0.
  const InMemoryTrainingSet six = six_category_set(96, 5);
  InMemoryTrainingSet zeroed({1, 30, 32});
  for (std::size_t i = 0; i < six.size(); ++i) {
    const int c = six.category(i);
    zeroed.add(six.frame(i), six.curvature_per_m(i), 1.0f, c >= 4 ? 0 : c);
  }
  for (const char* arch : {"mlp:K=4", "cnn:B=4"}) {
    Model a = make_model(arch, HeadKind::kBins, BinLayout{}, InputSpec{}, 7, "a");
    Model b = make_model(arch, HeadKind::kBins, BinLayout{}, InputSpec{}, 7, "b");
    TrainConfig c;
    c.epochs = 2;
    train(a, six, &six, c);
    train(b, zeroed, &zeroed, c);
    for (std::size_t i = 0; i < a.net.param_count(); ++i)
      ASSERT_EQ(a.net.params()[i], b.net.params()[i]) << arch;
  }
  std::int32_t cats[5] = {0, 3, 4, 5, -1};
  default_unknown_categories(cats, 5, 4);
  EXPECT_EQ(cats[1], 3);
  EXPECT_EQ(cats[2], 0);
  EXPECT_EQ(cats[3], 0);
  EXPECT_EQ(cats[4], 0);
}

TEST(ConditionTraining, AnUnconditionedModelIgnoresTheSetsCategories) {
  // The default cnn still trains from a set with categories, exactly as from one without.
  const InMemoryTrainingSet with = category_set(64, 3);
  InMemoryTrainingSet without({1, 30, 32});
  for (std::size_t i = 0; i < with.size(); ++i) without.add(with.frame(i), with.curvature_per_m(i));
  Model a = make_model("mlp", HeadKind::kBins, BinLayout{}, InputSpec{}, 7, "a");
  Model b = make_model("mlp", HeadKind::kBins, BinLayout{}, InputSpec{}, 7, "b");
  TrainConfig c;
  c.epochs = 2;
  train(a, with, nullptr, c);
  train(b, without, nullptr, c);
  for (std::size_t i = 0; i < a.net.param_count(); ++i)
    ASSERT_EQ(a.net.params()[i], b.net.params()[i]);
}

}  // namespace
}  // namespace alvinn::nets
