// ONNX out: the protobuf pieces, the graph a model exports to (read back by our reader), and
// the same outputs as alvinn's forward when OpenCV's DNN module runs it, for every kind of
// layer and input normalisation the model files hold; Debian's onnx checker accepts the files.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <opencv2/dnn.hpp>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "nets/arch.h"
#include "nets/input_normalisation.h"
#include "nets/model.h"
#include "nets/onnx/onnx_model.h"
#include "nets/onnx/protobuf.h"
#include "nets/synthetic_road.h"
#include "nets/trainer.h"
#include "tests/nets/tolerances.h"

namespace alvinn::nets::onnx {
namespace {

namespace fs = std::filesystem;

class OnnxExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("alvinn_onnx_export_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }
  fs::path dir_;
};

// A model of `arch` as initialised from `seed`, with the given input normalisation.
Model test_model(const std::string& arch, HeadKind head, bool per_pixel, std::uint64_t seed) {
  InputSpec in;
  const Network probe = build_network(expand_architecture(arch, "test"), "test");
  in.channels = probe.input_shape().c;
  in.height = probe.input_shape().h;
  in.width = probe.input_shape().w;
  in.mean = 110.0f;
  in.scale = 1.0f / 60.0f;
  std::mt19937_64 rng(seed);
  if (per_pixel) {
    std::uniform_real_distribution<float> mean(40.0f, 200.0f), scale(0.005f, 0.1f);
    for (int i = 0; i < in.shape().size(); ++i) {
      in.pixel_mean.push_back(mean(rng));
      in.pixel_scale.push_back(scale(rng));
    }
  }
  BinLayout bins;
  Model m = make_model(expand_architecture(arch, "test"), head, bins, in, seed, "test");
  return m;
}

// A model of `arch` trained for a few epochs on the synthetic road task (nets/synthetic_road.h),
// with per-pixel normalisation fitted on its frames when asked; *frames gets n other frames of
// the task.
Model trained_model(const std::string& arch, bool per_pixel, int n,
                    std::vector<std::uint8_t>* frames) {
  const InMemoryTrainingSet set = make_synthetic_road({}, 1200, 3);
  InputSpec in;
  if (per_pixel) fit_pixel_normalisation(set, in);
  Model m = make_model(expand_architecture(arch, "test"), HeadKind::kBins, {}, in, 9, "test");
  TrainConfig config;
  config.epochs = 3;
  train(m, set, nullptr, config);
  const InMemoryTrainingSet other = make_synthetic_road({}, n, 4);
  frames->clear();
  for (int i = 0; i < n; ++i)
    frames->insert(frames->end(), other.frame(i), other.frame(i) + in.shape().size());
  return m;
}

// Random frames (n × C·H·W bytes, CHW per frame).
std::vector<std::uint8_t> random_frames(const InputSpec& in, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::uint8_t> f(static_cast<std::size_t>(n) * in.shape().size());
  for (auto& b : f) b = static_cast<std::uint8_t>(rng() & 0xff);
  return f;
}

// max |alvinn forward − OpenCV forward of the exported graph| over n frames (random ones
// unless given).
double max_forward_difference(const Model& m, const fs::path& file, int n,
                              std::vector<std::uint8_t> frames = {}) {
  save_onnx(m, file);
  cv::dnn::Net net = cv::dnn::readNetFromONNX(file.string());
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  if (frames.empty()) frames = random_frames(m.input, n, 5);
  const int k = m.net.output_shape().size();

  Workspace ws;
  ws.prepare(m.net, n);
  normalise_frames(m.input, frames.data(), n, ws.input());
  m.net.forward(ws);

  const int shape[] = {n, m.input.channels, m.input.height, m.input.width};
  cv::Mat blob(4, shape, CV_32F);
  for (std::size_t i = 0; i < frames.size(); ++i) blob.ptr<float>()[i] = frames[i];
  net.setInput(blob);
  const cv::Mat out = net.forward();
  EXPECT_EQ(out.total(), static_cast<std::size_t>(n) * k);
  if (out.total() != static_cast<std::size_t>(n) * k) return 1e9;
  double worst = 0, largest = 0;
  for (std::size_t i = 0; i < out.total(); ++i) {
    const double a = ws.output().data()[i], b = out.ptr<float>()[i];
    worst = std::max(worst, std::abs(a - b));
    largest = std::max(largest, std::abs(a));
  }
  std::printf(
      "[ measured ] %s: max |alvinn - OpenCV| %.3g over %zu outputs, largest |output| %.3g\n",
      file.filename().c_str(), worst, out.total(), largest);
  // Outputs that are all ~0 would make any comparison pass.
  EXPECT_GT(largest, 0.05) << "the test model's outputs are too small to compare";
  return worst;
}

TEST(Protobuf, FieldsReadBackAsWritten) {
  ProtoWriter w;
  w.varint(1, 300);
  w.varint(2, -2);
  w.fixed_float(3, 1.5f);
  w.string(4, "frames");
  const std::int64_t ints[] = {1, 128, 1 << 20};
  w.packed_int64(5, ints);
  ProtoReader r(w.data(), "t");
  ProtoField f;
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.number, 1);
  EXPECT_EQ(f.value, 300u);
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(static_cast<std::int64_t>(f.value), -2);
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.wire_type, 5);
  float v;
  const auto bits = static_cast<std::uint32_t>(f.value);
  std::memcpy(&v, &bits, 4);
  EXPECT_EQ(v, 1.5f);
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.text(), "frames");
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.bytes.size(), 1u + 2u + 3u);
  EXPECT_FALSE(r.next(f));
}

TEST(Protobuf, TruncatedOrGarbageInputIsAnErrorNamingTheSource) {
  ProtoWriter w;
  w.string(7, std::string(100, 'x'));
  auto bytes = w.data();
  bytes.resize(50);
  ProtoReader r(bytes, "cut.onnx");
  ProtoField f;
  try {
    r.next(f);
    FAIL() << "a truncated field was read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.onnx: not an ONNX file"), std::string::npos)
        << e.what();
  }
  const std::string text = "this is not a protobuf message at all";
  const std::vector<std::uint8_t> junk(text.begin(), text.end());
  EXPECT_THROW(read_graph_info(junk, "junk.onnx"), Error);
  EXPECT_THROW(read_graph_info({}, "empty.onnx"), Error);
}

TEST_F(OnnxExport, GraphDeclaresFramesInOutputsOutAndTheBinLayout) {
  const Model m = test_model("cnn", HeadKind::kBins, false, 3);
  save_onnx(m, path("cnn.onnx"));
  const GraphInfo info = read_graph_info_file(path("cnn.onnx"));
  EXPECT_EQ(info.ir_version, 7);
  EXPECT_EQ(info.opset, 13);
  ASSERT_EQ(info.inputs.size(), 1u);  // the weights are initializers, not inputs
  EXPECT_EQ(info.inputs[0].name, "frames");
  EXPECT_EQ(info.inputs[0].elem_type, 1);
  EXPECT_EQ(info.inputs[0].dims, (std::vector<std::int64_t>{-1, 1, 30, 32}));
  ASSERT_EQ(info.outputs.size(), 1u);
  EXPECT_EQ(info.outputs[0].name, "outputs");
  EXPECT_EQ(info.outputs[0].dims, (std::vector<std::int64_t>{-1, 30}));
  ASSERT_NE(info.find(kKeyHead), nullptr);
  EXPECT_EQ(*info.find(kKeyHead), "bins");
  EXPECT_EQ(*info.find(kKeyBinCount), "30");
  EXPECT_EQ(std::strtof(info.find(kKeyKappaMax)->c_str(), nullptr), m.bins.kappa_max_per_m);
  EXPECT_EQ(std::strtof(info.find(kKeySigma)->c_str(), nullptr), m.bins.sigma_bins);
  EXPECT_EQ(*info.find(kKeyDecode), "gaussian_fit");
  EXPECT_EQ(*info.find(kKeyInputScaling), "raw_0_255");
  EXPECT_EQ(*info.find(kKeyCommand), "none");
  EXPECT_EQ(*info.find(kKeyArchitecture), m.architecture);
  // Every bin's centre, in order, read back exactly.
  const std::string& centres = *info.find(kKeyCentres);
  int i = 0;
  for (std::size_t start = 0; start <= centres.size(); ++i) {
    const std::size_t end = std::min(centres.find(',', start), centres.size());
    EXPECT_EQ(std::strtof(centres.substr(start, end - start).c_str(), nullptr),
              m.bins.centre_per_m(i));
    start = end + 1;
  }
  EXPECT_EQ(i, m.bins.count);
}

TEST_F(OnnxExport, OpenCvRunsTheMlpWithPerPixelNormalisationLikeAlvinn) {
  const Model m = test_model("mlp", HeadKind::kBins, true, 11);
  EXPECT_LE(max_forward_difference(m, path("mlp.onnx"), 4), testing::kOnnxForwardTol);
}

TEST_F(OnnxExport, OpenCvRunsTheCnnLikeAlvinn) {
  const Model m = test_model("cnn", HeadKind::kBins, false, 12);
  EXPECT_LE(max_forward_difference(m, path("cnn.onnx"), 4), testing::kOnnxForwardTol);
}

TEST_F(OnnxExport, OpenCvRunsTheColourCnnWithPerPixelNormalisationLikeAlvinn) {
  const Model m = test_model("cnn:C=3", HeadKind::kBins, true, 13);
  EXPECT_LE(max_forward_difference(m, path("cnn3.onnx"), 3), testing::kOnnxForwardTol);
}

TEST_F(OnnxExport, OpenCvRunsTrainedNetworksOnRoadFramesLikeAlvinn) {
  std::vector<std::uint8_t> frames;
  const Model mlp = trained_model("mlp", true, 16, &frames);
  EXPECT_LE(max_forward_difference(mlp, path("mlp-trained.onnx"), 16, frames),
            testing::kOnnxForwardTol);
  const Model cnn = trained_model("cnn", false, 16, &frames);
  EXPECT_LE(max_forward_difference(cnn, path("cnn-trained.onnx"), 16, frames),
            testing::kOnnxForwardTol);
}

TEST_F(OnnxExport, OpenCvRunsEveryOtherLayerKindLikeAlvinn) {
  // Padding, unequal strides, tanh and sigmoid as their own layers, an explicit flatten,
  // a ReLU fused into fc, odd sizes, and a regression head.
  const std::string arch =
      "in 1x30x32 | conv 3x3 7 s1x2 p1 tanh | conv 5x3 5 s2 p2x1 relu | sigmoid | flatten | "
      "fc 13 relu | tanh | fc 1";
  const Model m = test_model(arch, HeadKind::kRegression, false, 14);
  EXPECT_LE(max_forward_difference(m, path("odd.onnx"), 3), testing::kOnnxForwardTol);
  const GraphInfo info = read_graph_info_file(path("odd.onnx"));
  EXPECT_EQ(*info.find(kKeyHead), "regression");
  EXPECT_EQ(info.outputs[0].dims, (std::vector<std::int64_t>{-1, 1}));
}

// max |alvinn forward − OpenCV forward| of a command-conditioned model over n random frames
// with every command in turn (the graph's second input "command", one-hot rows).
double max_forward_difference_with_commands(const Model& m, const fs::path& file, int n) {
  save_onnx(m, file);
  const GraphInfo info = read_graph_info_file(file);
  EXPECT_EQ(info.inputs.size(), 2u);
  if (info.inputs.size() != 2) return 1e9;
  EXPECT_EQ(info.inputs[1].name, "command");
  EXPECT_EQ(info.inputs[1].dims, (std::vector<std::int64_t>{1, 4}));
  EXPECT_EQ(*info.find(kKeyCommand), "one_hot_4");
  cv::dnn::Net net = cv::dnn::readNetFromONNX(file.string());
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  const std::vector<std::uint8_t> frames = random_frames(m.input, n, 6);
  const int k = m.net.output_shape().size();
  Workspace ws;
  ws.prepare(m.net, n);
  normalise_frames(m.input, frames.data(), n, ws.input());
  const int shape[] = {n, m.input.channels, m.input.height, m.input.width};
  cv::Mat blob(4, shape, CV_32F);
  for (std::size_t i = 0; i < frames.size(); ++i) blob.ptr<float>()[i] = frames[i];
  double worst = 0, spread = 0;
  std::vector<float> first;
  for (int shift = 0; shift < 4; ++shift) {
    cv::Mat command = cv::Mat::zeros(n, 4, CV_32F);
    for (int s = 0; s < n; ++s) {
      ws.condition()[s] = (s + shift) % 4;
      command.at<float>(s, (s + shift) % 4) = 1.0f;
    }
    m.net.forward(ws);
    net.setInput(blob, "frames");
    net.setInput(command, "command");
    const cv::Mat out = net.forward();
    EXPECT_EQ(out.total(), static_cast<std::size_t>(n) * k);
    if (out.total() != static_cast<std::size_t>(n) * k) return 1e9;
    for (std::size_t i = 0; i < out.total(); ++i) {
      worst = std::max(worst, std::abs(double(ws.output().data()[i]) - out.ptr<float>()[i]));
      if (shift == 0) first.push_back(ws.output().data()[i]);
      else spread = std::max(spread, std::abs(double(ws.output().data()[i]) - first[i]));
    }
  }
  std::printf("[ measured ] %s: max |alvinn - OpenCV| %.3g over 4 commands, outputs change by "
              "up to %.3g with the command\n",
              file.filename().c_str(), worst, spread);
  // The command must matter, or the comparison would not test its input.
  EXPECT_GT(spread, 0.01);
  return worst;
}

TEST_F(OnnxExport, OpenCvRunsBothCommandFormsLikeAlvinn) {
  for (const char* arch : {"cnn:K=4", "cnn:B=4", "mlp:K=4"}) {
    Model m = test_model(arch, HeadKind::kBins, false, 21);
    // Non-zero biases, so that every head differs.
    for (float& p : m.net.params())
      if (p == 0.0f) p = 0.03f;
    std::string name = arch;
    for (char& ch : name)
      if (ch == ':' || ch == '=') ch = '_';
    EXPECT_LE(max_forward_difference_with_commands(m, path(name + ".onnx"), 5),
              testing::kOnnxForwardTol)
        << arch;
  }
}

TEST_F(OnnxExport, DebiansOnnxCheckerAcceptsEveryExport) {
  if (std::system("/usr/bin/python3 -c 'import onnx' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3-onnx is not installed (tools/install-deps.sh installs it): the "
                    "ONNX checker did not run";
  }
  const std::vector<std::pair<std::string, Model>> models = [] {
    std::vector<std::pair<std::string, Model>> v;
    v.emplace_back("mlp", test_model("mlp", HeadKind::kBins, true, 1));
    v.emplace_back("cnn", test_model("cnn", HeadKind::kBins, false, 2));
    v.emplace_back("cnn3", test_model("cnn:C=3", HeadKind::kBins, true, 3));
    v.emplace_back("cnn-command", test_model("cnn:K=4", HeadKind::kBins, false, 4));
    v.emplace_back("cnn-branched", test_model("cnn:B=4", HeadKind::kBins, false, 5));
    v.emplace_back("gauss", test_model("in 1x30x32 | conv 3x3 4 p1 | flatten | fc 2",
                                       HeadKind::kGaussian, false, 4));
    return v;
  }();
  for (const auto& [name, model] : models) {
    const fs::path file = path(name + ".onnx");
    save_onnx(model, file);
    // full_check also runs the shape inference, which checks every node's shapes.
    const std::string cmd =
        "/usr/bin/python3 -c \"import onnx, sys; m = onnx.load(sys.argv[1]); "
        "onnx.checker.check_model(m, full_check=True); print('OK')\" " +
        file.string() + " 2>&1";
    FILE* pipe = ::popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buf[256];
    while (std::fgets(buf, sizeof buf, pipe)) out += buf;
    const int status = ::pclose(pipe);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << name << ": " << out;
    EXPECT_EQ(out, "OK\n") << name;
  }
}

TEST_F(OnnxExport, OnlyOnnxFilesAreReplaced) {
  save_onnx(test_model("mlp", HeadKind::kBins, false, 1), path("a.onnx"));
  EXPECT_TRUE(kOnnxFileKind.recognises(path("a.onnx")));
  {
    std::FILE* f = std::fopen(path("text.onnx").c_str(), "w");
    std::fputs("hello", f);
    std::fclose(f);
  }
  EXPECT_FALSE(kOnnxFileKind.recognises(path("text.onnx")));
}

}  // namespace
}  // namespace alvinn::nets::onnx
