#include "nets/model_file.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace alvinn::nets {
namespace {

namespace fs = std::filesystem;

// Each test writes into its own folder under the build tree's temp dir.
class ModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("alvinn_model_file_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const char* name) const { return dir_ / name; }
  static void write(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  // Error message of loading p ("" when it loads).
  static std::string load_error(const fs::path& p) {
    try {
      load_model(p);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  // Rewrites the trailing checksum so a deliberately altered body passes that check.
  static void reseal(std::vector<std::uint8_t>& bytes) {
    const std::uint64_t h = fnv1a64(std::span(bytes).first(bytes.size() - 8));
    std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
  }
  static Model sample_model() {
    BinLayout bins;
    bins.count = 21;
    bins.kappa_max_per_m = 0.08f;
    bins.sigma_bins = 1.5f;
    InputSpec in;
    in.mean = 100.0f;
    in.scale = 0.01f;
    return make_model("mlp:H=8,N=21", HeadKind::kBins, bins, in, 17, "test");
  }
  fs::path dir_;
};

TEST_F(ModelFile, SaveLoadRoundTripIsBitExact) {
  Model m = sample_model();
  save_model(m, path("m.alv"));
  Model back = load_model(path("m.alv"));
  EXPECT_EQ(back.architecture, m.architecture);
  EXPECT_EQ(back.head, m.head);
  EXPECT_EQ(back.bins, m.bins);
  EXPECT_EQ(back.input, m.input);
  ASSERT_EQ(back.net.param_count(), m.net.param_count());
  EXPECT_EQ(std::memcmp(back.net.params().data(), m.net.params().data(),
                        m.net.param_count() * sizeof(float)),
            0);
  EXPECT_EQ(serialize_model(back), serialize_model(m));
  // The atomic save leaves no temporary behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(ModelFile, EveryHeadRoundTrips) {
  for (auto [arch, head] :
       {std::pair{"mlp:N=1", HeadKind::kRegression}, std::pair{"cnn:N=2", HeadKind::kGaussian}}) {
    Model m = make_model(arch, head, BinLayout{}, InputSpec{}, 3, "test");
    save_model(m, path("h.alv"));
    Model back = load_model(path("h.alv"));
    EXPECT_EQ(back.head, head);
    EXPECT_EQ(serialize_model(back), serialize_model(m));
  }
}

TEST_F(ModelFile, TruncatedFilesAreRejected) {
  const auto bytes = serialize_model(sample_model());
  for (std::size_t keep :
       {std::size_t{0}, std::size_t{4}, std::size_t{8}, std::size_t{11}, std::size_t{12},
        std::size_t{30}, std::size_t{60}, bytes.size() / 2, bytes.size() - 9, bytes.size() - 1}) {
    write(path("t.alv"), std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + keep));
    const std::string e = load_error(path("t.alv"));
    EXPECT_EQ(e.rfind(path("t.alv").string() + ": ", 0), 0u) << keep << ": " << e;
    EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("magic") != std::string::npos ||
                e.find("checksum") != std::string::npos)
        << keep << ": " << e;
  }
}

TEST_F(ModelFile, FlippedBytesAreRejected) {
  const auto bytes = serialize_model(sample_model());
  for (std::size_t at : {std::size_t{9}, std::size_t{13}, std::size_t{20}, std::size_t{50},
                         std::size_t{70}, bytes.size() / 2, bytes.size() - 12, bytes.size() - 3}) {
    auto bad = bytes;
    bad[at] ^= 0x40;
    write(path("f.alv"), bad);
    const std::string e = load_error(path("f.alv"));
    EXPECT_NE(e, "") << "flip at " << at;
    EXPECT_EQ(e.rfind(path("f.alv").string() + ": ", 0), 0u) << e;
  }
}

TEST_F(ModelFile, WrongMagicIsRejected) {
  auto bytes = serialize_model(sample_model());
  bytes[0] = 'X';
  write(path("w.alv"), bytes);
  EXPECT_EQ(load_error(path("w.alv")),
            path("w.alv").string() + ": not an alvinn model file (wrong magic)");
}

TEST_F(ModelFile, NewerVersionIsRejected) {
  auto bytes = serialize_model(sample_model());
  const std::uint32_t v = kModelFormatVersion + 1;
  std::memcpy(bytes.data() + 8, &v, 4);
  reseal(bytes);
  write(path("v.alv"), bytes);
  const std::string want = "version " + std::to_string(v) +
                           " is newer than this program supports (" +
                           std::to_string(kModelFormatVersion) + ")";
  EXPECT_NE(load_error(path("v.alv")).find(want), std::string::npos);
}

TEST_F(ModelFile, PerPixelNormalisationRoundTrips) {
  Model m = sample_model();
  const std::size_t n = m.input.shape().size();
  for (std::size_t j = 0; j < n; ++j) {
    m.input.pixel_mean.push_back(50.0f + 0.1f * j);
    m.input.pixel_scale.push_back(0.02f + 1e-5f * j);
  }
  save_model(m, path("p.alv"));
  Model back = load_model(path("p.alv"));
  EXPECT_TRUE(back.input.per_pixel());
  EXPECT_EQ(back.input, m.input);
  EXPECT_EQ(serialize_model(back), serialize_model(m));
}

// The image of an older version: without the warp knee at 28 (versions < 4) and without the
// per-pixel count (version 1, at 48 once the knee is gone). Only for uniform layouts.
std::vector<std::uint8_t> older_image(const Model& m, std::uint32_t version) {
  auto bytes = serialize_model(m);
  float knee = 1;
  std::memcpy(&knee, bytes.data() + 28, 4);
  EXPECT_EQ(knee, 0.0f);
  bytes.erase(bytes.begin() + 28, bytes.begin() + 32);
  if (version < kModelVersionPixelNormalisation) {
    std::uint32_t count = 1;
    std::memcpy(&count, bytes.data() + 48, 4);
    EXPECT_EQ(count, 0u);
    bytes.erase(bytes.begin() + 48, bytes.begin() + 52);
  }
  std::memcpy(bytes.data() + 8, &version, 4);
  const std::uint64_t h = fnv1a64(std::span(bytes).first(bytes.size() - 8));
  std::memcpy(bytes.data() + bytes.size() - 8, &h, 8);
  return bytes;
}

TEST_F(ModelFile, EveryOlderVersionStillLoads) {
  // Versions 1 to kModelFormatVersion − 1: 1 has no per-pixel count, none has the warp knee
  // (version 3 is the command input's, which this uniform, command-free image lacks too).
  const Model m = sample_model();
  for (std::uint32_t v = 1; v < kModelVersionBinWarp; ++v) {
    SCOPED_TRACE("version " + std::to_string(v));
    write(path("old.alv"), older_image(m, v));
    Model back = load_model(path("old.alv"));
    EXPECT_FALSE(back.input.per_pixel());
    EXPECT_EQ(back.input, m.input);
    EXPECT_TRUE(back.bins.uniform());
    EXPECT_EQ(back.bins, m.bins);
    EXPECT_EQ(serialize_model(back), serialize_model(m));
  }
}

TEST_F(ModelFile, WarpedBinLayoutRoundTrips) {
  BinLayout bins = junction_bin_layout();
  const Model m = make_model("mlp:H=8,N=40", HeadKind::kBins, bins, InputSpec{}, 5, "test");
  save_model(m, path("j.alv"));
  const Model back = load_model(path("j.alv"));
  EXPECT_EQ(back.bins, bins);
  EXPECT_FALSE(back.bins.uniform());
  EXPECT_EQ(serialize_model(back), serialize_model(m));
}

TEST_F(ModelFile, NegativeWarpKneeIsRejected) {
  auto bytes = serialize_model(sample_model());
  const float knee = -0.01f;
  std::memcpy(bytes.data() + 28, &knee, 4);
  reseal(bytes);
  write(path("k.alv"), bytes);
  EXPECT_NE(load_error(path("k.alv")).find("warp knee"), std::string::npos);
}

// A model file written by main before the warp (format version 2) with main's own code, and
// the curvatures main decoded from it, to the bit. Made by a 30-line program linked against
// main's alvinn_nets (2026-12-22): make_model("mlp:H=4,N=30", kBins, BinLayout{},
// InputSpec{}, seed 16), save_model, then forward on the frames of main_frame(f) and
// decode_curvature with argmax, centre of mass and Gaussian fit; and Gaussian-fit decodes of
// the logits −(i − c)²/8, c = −1.5 + 4.37·k.
std::vector<std::uint8_t> main_frame(int f) {
  std::vector<std::uint8_t> px(30 * 32);
  for (int j = 0; j < 30 * 32; ++j) {
    px[j] = static_cast<std::uint8_t>((j * (7 + 13 * f) + 31 * f) % 256);
  }
  return px;
}

TEST_F(ModelFile, AModelWrittenByMainBeforeTheWarpDecodesExactlyAsBefore) {
  const fs::path file = fs::path(ALVINN_SOURCE_DIR) / "tests" / "data" / "nets" / "main_v2_mlp.alv";
  Model m = load_model(file);
  EXPECT_EQ(m.bins, BinLayout{});
  EXPECT_TRUE(m.bins.uniform());
  const float want[4][3] = {{0x1.a7b962p-6f, 0x1.aae492p-6f, 0x1.af0a16p-6f},
                            {-0x1.fc780ep-7f, -0x1.ff1138p-7f, -0x1.013dccp-6f},
                            {0x1.a7b962p-6f, 0x1.a978f2p-6f, 0x1.acce42p-6f},
                            {0x1.a7b962p-6f, 0x1.aa57d6p-6f, 0x1.b7cffep-6f}};
  Workspace ws;
  ws.prepare(m.net, 1);
  for (int f = 0; f < 4; ++f) {
    const auto px = main_frame(f);
    normalise_frames(m.input, px.data(), 1, ws.input());
    m.net.forward(ws);
    const std::span<const float> out(ws.output().data(), ws.output().sample_size());
    const BinDecode methods[3] = {BinDecode::kArgmax, BinDecode::kCentreOfMass,
                                  BinDecode::kGaussianFit};
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(decode_curvature(m.head, m.bins, out, methods[d]), want[f][d])
          << "frame " << f << " decoder " << d;
    }
  }
  const float humps[8] = {-0x1.eb851ep-6f, -0x1.8a3ba2p-6f, -0x1.ec32aep-7f, -0x1.87dc3p-8f,
                          0x1.9159fp-9f,   0x1.8c9b0cp-7f,  0x1.5a6fd2p-6f,  0x1.eb851ep-6f};
  for (int c = 0; c < 8; ++c) {
    std::vector<float> z(30);
    const float centre = -1.5f + 4.37f * c;
    for (int i = 0; i < 30; ++i) z[i] = -(i - centre) * (i - centre) / 8.0f;
    EXPECT_EQ(decode_curvature(HeadKind::kBins, m.bins, z, BinDecode::kGaussianFit), humps[c])
        << "hump " << c;
  }
}

TEST_F(ModelFile, PerPixelCountOtherThanTheInputIsRejected) {
  auto bytes = serialize_model(sample_model());
  const std::uint32_t five = 5;
  std::memcpy(bytes.data() + 52, &five, 4);
  reseal(bytes);
  write(path("c.alv"), bytes);
  EXPECT_NE(
      load_error(path("c.alv")).find("per-pixel normalisation has 5 values but the input has 960"),
      std::string::npos)
      << load_error(path("c.alv"));
}

TEST_F(ModelFile, ArchitectureMismatchIsRejected) {
  // Replace "H=8" hidden units by a description with 9: same length text, other weights.
  Model m = sample_model();
  auto bytes = serialize_model(m);
  const std::string from = "fc 8 sigmoid", to = "fc 9 sigmoid";
  auto it = std::search(bytes.begin(), bytes.end(), from.begin(), from.end());
  ASSERT_NE(it, bytes.end());
  std::copy(to.begin(), to.end(), it);
  reseal(bytes);
  write(path("a.alv"), bytes);
  const std::string e = load_error(path("a.alv"));
  EXPECT_NE(e.find("architecture mismatch: the file holds " + std::to_string(m.net.param_count()) +
                   " weights"),
            std::string::npos)
      << e;
}

TEST_F(ModelFile, InconsistentFieldsAreRejected) {
  auto bytes = serialize_model(sample_model());
  const std::int32_t bins = 30;  // the architecture has 21 outputs
  std::memcpy(bytes.data() + 16, &bins, 4);
  reseal(bytes);
  write(path("i.alv"), bytes);
  EXPECT_NE(load_error(path("i.alv")).find("21 outputs but the bins head needs 30"),
            std::string::npos);
}

// Issue 19, item 9: a 147-byte file with a valid checksum whose architecture asks for
// ~429 TB made the loader allocate before it compared the parameter count with the file's
// size ("unexpected error: std::bad_alloc", no file named). The sizes are compared first.
TEST_F(ModelFile, ASmallFileAskingForAHugeNetworkIsRejectedBeforeAllocating) {
  Model m = sample_model();
  auto bytes = serialize_model(m);
  // Header up to the architecture length at 56 (no per-pixel values), then a new text, a
  // parameter count of 0 and the checksum: no weights at all.
  bytes.resize(56);
  const std::string arch = "in 64x4096x4096 | fc 100000";
  const auto put = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  };
  const auto len = static_cast<std::uint32_t>(arch.size());
  put(&len, 4);
  put(arch.data(), arch.size());
  const std::uint64_t count = 0, sum_placeholder = 0;
  put(&count, 8);
  put(&sum_placeholder, 8);
  reseal(bytes);
  ASSERT_LT(bytes.size(), 150u);
  write(path("bomb.alv"), bytes);
  const std::string e = load_error(path("bomb.alv"));
  EXPECT_EQ(e.rfind(path("bomb.alv").string() + ": ", 0), 0u) << e;
  // And with a parameter count that matches the text but not the file's size.
  bytes.resize(56 + 4 + arch.size());
  const std::uint64_t huge = std::uint64_t{64} * 4096 * 4096 * 100000 + 100000;
  put(&huge, 8);
  put(&sum_placeholder, 8);
  reseal(bytes);
  write(path("bomb2.alv"), bytes);
  const std::string e2 = load_error(path("bomb2.alv"));
  EXPECT_NE(e2.find("weight block"), std::string::npos) << e2;
}

TEST_F(ModelFile, MissingFileIsRejected) {
  EXPECT_EQ(load_error(path("none.alv")).rfind(path("none.alv").string() + ": cannot read", 0), 0u);
}

TEST_F(ModelFile, UnwritablePathIsReported) {
  try {
    save_model(sample_model(), dir_ / "no" / "such" / "dir" / "m.alv");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("m.alv"), std::string::npos);
  }
}

}  // namespace
}  // namespace alvinn::nets
