// ONNX in: the policy contract of docs/ONNX.md (each way to break it is one clear error naming
// the file), graphs of other producers that keep it (a plain curvature output, no metadata),
// and an exported model deciding as its .alv does, run through OpenCV's DNN module.

#include "drive/drivers/onnx_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "drive/drivers/model_policy.h"
#include "drive/drivers/net_policy.h"
#include "nets/arch.h"
#include "nets/model.h"
#include "nets/onnx/onnx_ir.h"
#include "nets/onnx/onnx_model.h"
#include "nets/onnx/protobuf.h"
#include "tests/drive/test_util.h"

namespace alvinn::drive {
namespace {

namespace fs = std::filesystem;
namespace ir = nets::onnx::ir;
using nets::onnx::ProtoWriter;
using testing::ScratchDir;

// A graph of another producer: `input_dims` floats in (0 = a symbolic dimension), Flatten,
// then a Gemm to `outputs` values (weights `w`, bias `b`), declared as `output_dims`, with
// the given metadata.
std::vector<std::uint8_t> foreign_graph(
    const std::vector<std::int64_t>& input_dims, int outputs, float w, float b,
    const std::vector<std::int64_t>& output_dims,
    const std::vector<std::pair<std::string, std::string>>& metadata) {
  std::int64_t per_frame = 1;
  for (std::size_t i = 1; i < input_dims.size(); ++i) per_frame *= input_dims[i];
  auto tensor = [](const std::string& name, std::vector<std::int64_t> dims, std::size_t n,
                   float v) {
    ProtoWriter t;
    for (auto d : dims) t.varint(ir::kTensorDims, d);
    t.varint(ir::kTensorDataType, ir::kFloat);
    t.string(ir::kTensorName, name);
    std::vector<float> values(n, v);
    std::vector<std::uint8_t> raw(n * 4);
    std::memcpy(raw.data(), values.data(), raw.size());
    t.bytes(ir::kTensorRawData, raw);
    return t;
  };
  auto value = [](const std::string& name, const std::vector<std::int64_t>& dims) {
    ProtoWriter shape;
    for (auto d : dims) {
      ProtoWriter dim;
      if (d == 0) {
        dim.string(ir::kDimParam, "batch");
      } else {
        dim.varint(ir::kDimValue, d);
      }
      shape.message(ir::kShapeDim, dim);
    }
    ProtoWriter tt;
    tt.varint(ir::kTensorTypeElemType, ir::kFloat);
    tt.message(ir::kTensorTypeShape, shape);
    ProtoWriter type;
    type.message(ir::kTypeTensor, tt);
    ProtoWriter v;
    v.string(ir::kValueName, name);
    v.message(ir::kValueType, type);
    return v;
  };
  auto node = [](const char* op, std::vector<std::string> in, const std::string& out,
                 const char* attr, std::int64_t attr_value) {
    ProtoWriter n;
    for (auto& i : in) n.string(ir::kNodeInput, i);
    n.string(ir::kNodeOutput, out);
    n.string(ir::kNodeOpType, op);
    ProtoWriter a;
    a.string(ir::kAttrName, attr);
    a.varint(ir::kAttrI, attr_value);
    a.varint(ir::kAttrType, ir::kAttrTypeInt);
    n.message(ir::kNodeAttribute, a);
    return n;
  };
  ProtoWriter g;
  g.message(ir::kGraphNode, node("Flatten", {"image"}, "flat", "axis", 1));
  g.message(ir::kGraphNode, node("Gemm", {"flat", "W", "B"}, "steer", "transB", 1));
  g.string(ir::kGraphName, "foreign");
  g.message(ir::kGraphInitializer,
            tensor("W", {outputs, per_frame}, static_cast<std::size_t>(outputs * per_frame), w));
  g.message(ir::kGraphInitializer, tensor("B", {outputs}, static_cast<std::size_t>(outputs), b));
  g.message(ir::kGraphInput, value("image", input_dims));
  g.message(ir::kGraphOutput, value("steer", output_dims));
  ProtoWriter m;
  m.varint(ir::kModelIrVersion, 7);
  m.string(ir::kModelProducerName, "someone-else");
  m.message(ir::kModelGraph, g);
  ProtoWriter opset;
  opset.string(ir::kOpsetDomain, "");
  opset.varint(ir::kOpsetVersion, 13);
  m.message(ir::kModelOpsetImport, opset);
  for (const auto& [k, v] : metadata) {
    ProtoWriter e;
    e.string(ir::kEntryKey, k);
    e.string(ir::kEntryValue, v);
    m.message(ir::kModelMetadataProps, e);
  }
  return m.data();
}

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

// The message of loading `file` as a policy ("" when it loads).
std::string load_error(const fs::path& file) {
  try {
    load_model_policy(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

Observation frame_observation(int rows, int cols, int channels, std::uint64_t seed) {
  Observation obs;
  obs.frame.rows = rows;
  obs.frame.cols = cols;
  obs.frame.channels = channels;
  std::mt19937_64 rng(seed);
  obs.frame.pixels.resize(static_cast<std::size_t>(rows * cols * channels));
  for (auto& p : obs.frame.pixels) p = static_cast<std::uint8_t>(rng() & 0xff);
  return obs;
}

const std::vector<std::pair<std::string, std::string>> kBinsMeta = {
    {"alvinn.head", "bins"}, {"alvinn.bins.count", "30"}, {"alvinn.bins.kappa_max_per_m", "0.03"}};

TEST(OnnxPolicy, AForeignGraphWithOneOutputAndNoMetadataSteersByCurvature) {
  ScratchDir dir("onnx-curvature");
  const fs::path file = dir.file("steer.onnx");
  write_bytes(file, foreign_graph({0, 1, 30, 32}, 1, 0.0f, 0.004f, {0, 1}, {}));
  ModelPolicy m = load_model_policy(file);
  EXPECT_EQ(m.camera.rows, 30);
  EXPECT_EQ(m.camera.cols, 32);
  EXPECT_FALSE(m.bins.has_value());
  const Action a = m.policy->act(frame_observation(30, 32, 1, 1), {});
  EXPECT_FLOAT_EQ(a.curvature_per_m, 0.004f);
  EXPECT_EQ(m.policy->name(), "steer.onnx");
}

TEST(OnnxPolicy, AForeignRgbGraphOfAnotherFrameSizeGetsItsCamera) {
  ScratchDir dir("onnx-rgb");
  const fs::path file = dir.file("rgb.onnx");
  write_bytes(file, foreign_graph({1, 3, 24, 40}, 30, 0.001f, 0.0f, {1, 30}, kBinsMeta));
  ModelPolicy m = load_model_policy(file);
  EXPECT_EQ(m.camera.rows, 24);
  EXPECT_EQ(m.camera.cols, 40);
  EXPECT_EQ(m.camera.colour, render::ColourMode::kRgb);
  ASSERT_TRUE(m.bins.has_value());
  EXPECT_EQ(m.bins->count, 30);
  // Every output is the same (the sum of the pixels / 1000): decoded as alvinn decodes equal
  // logits, with the layout of the metadata.
  const Action a = m.policy->act(frame_observation(24, 40, 3, 2), {});
  const std::vector<float> equal(30, 1.0f);
  EXPECT_FLOAT_EQ(a.curvature_per_m, nets::decode_curvature(nets::HeadKind::kBins, *m.bins, equal));
  EXPECT_EQ(a.activations.size(), 30u);
  // The wrong frame is refused, naming the policy.
  try {
    m.policy->act(frame_observation(30, 32, 1, 3), {});
    FAIL() << "a 30x32 gray frame went into a 24x40 rgb graph";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rgb.onnx"), std::string::npos) << e.what();
  }
}

TEST(OnnxPolicy, EachBrokenContractIsOneErrorNamingTheFileAndTheProblem) {
  ScratchDir dir("onnx-broken");
  struct Case {
    const char* file;
    std::vector<std::uint8_t> bytes;
    const char* problem;
  };
  const std::string text = "name,curvature\nnot,onnx\n";
  const std::vector<Case> cases = {
      {"text.onnx", std::vector<std::uint8_t>(text.begin(), text.end()), "not an ONNX file"},
      {"empty.onnx", {}, "not an ONNX file"},
      {"rank3.onnx", foreign_graph({1, 30, 32}, 1, 0, 0, {1, 1}, {}), "has shape [1, 30, 32]"},
      {"channels.onnx", foreign_graph({1, 2, 30, 32}, 1, 0, 0, {1, 1}, {}),
       "C = 1 (gray) or 3 (rgb)"},
      {"batch.onnx", foreign_graph({4, 1, 30, 32}, 1, 0, 0, {4, 1}, {}), "[N or 1, C, H, W]"},
      {"size.onnx", foreign_graph({1, 1, 30, 32}, 7, 0, 0, {1, 7}, kBinsMeta),
       "the bins head needs 30"},
      {"nometa.onnx", foreign_graph({1, 1, 30, 32}, 30, 0, 0, {1, 30}, {}),
       "no alvinn.head metadata"},
      {"nokappa.onnx", foreign_graph({1, 1, 30, 32}, 30, 0, 0, {1, 30}, {{"alvinn.head", "bins"}}),
       "missing metadata 'alvinn.bins.kappa_max_per_m'"},
      {"badcount.onnx",
       foreign_graph({1, 1, 30, 32}, 30, 0, 0, {1, 30},
                     {{"alvinn.head", "bins"},
                      {"alvinn.bins.count", "thirty"},
                      {"alvinn.bins.kappa_max_per_m", "0.03"}}),
       "'alvinn.bins.count' is 'thirty', not a number"},
      {"head.onnx", foreign_graph({1, 1, 30, 32}, 1, 0, 0, {1, 1}, {{"alvinn.head", "steering"}}),
       "'alvinn.head' is 'steering'"},
      {"scaling.onnx",
       foreign_graph({1, 1, 30, 32}, 1, 0, 0, {1, 1}, {{"alvinn.input.scaling", "minus_one_one"}}),
       "the only input scaling is raw_0_255"},
      // The declared output says 1 value but the graph computes 5: caught by the trial run.
      {"undeclared.onnx", foreign_graph({1, 1, 30, 32}, 5, 0, 0, {}, {}),
       "the graph outputs 5 values per frame but its head needs 1"},
  };
  for (const Case& c : cases) {
    const fs::path file = dir.file(c.file);
    write_bytes(file, c.bytes);
    const std::string e = load_error(file);
    EXPECT_NE(e.find(file.string() + ": "), std::string::npos) << c.file << ": " << e;
    EXPECT_NE(e.find(c.problem), std::string::npos) << c.file << ": " << e;
  }
  EXPECT_NE(load_error(dir.file("missing.onnx")).find("missing.onnx: cannot read"),
            std::string::npos);
}

TEST(OnnxPolicy, AnExportedModelDecidesAsItsAlvDoes) {
  ScratchDir dir("onnx-same");
  for (const char* arch : {"mlp", "cnn"}) {
    nets::InputSpec in;
    nets::Model m = nets::make_model(nets::expand_architecture(arch, "t"), nets::HeadKind::kBins,
                                     {}, in, 7, "t");
    for (float& p : m.net.params()) p *= 2.0f;
    const fs::path file = dir.file(std::string(arch) + ".onnx");
    nets::onnx::save_onnx(m, file);
    OnnxPolicy onnx(file);
    NetPolicy net(std::move(m), "net");
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Observation obs = frame_observation(30, 32, 1, seed);
      const Action a = onnx.act(obs, {});
      const Action b = net.act(obs, {});
      EXPECT_NEAR(a.curvature_per_m, b.curvature_per_m, 1e-6) << arch;
      ASSERT_EQ(a.activations.size(), b.activations.size());
      for (std::size_t i = 0; i < a.activations.size(); ++i)
        EXPECT_NEAR(a.activations[i], b.activations[i], 1e-5) << arch;
    }
  }
}

TEST(OnnxPolicy, AnExportedCommandModelHearsTheCommandAsItsAlvDoes) {
  ScratchDir dir("onnx-command");
  for (const char* arch : {"cnn:K=4", "cnn:B=4"}) {
    nets::Model m = nets::make_model(nets::expand_architecture(arch, "t"), nets::HeadKind::kBins,
                                     {}, {}, 8, "t");
    for (float& p : m.net.params()) p = p == 0.0f ? 0.05f : p;
    const fs::path file = dir.file(std::string(arch).substr(4) + ".onnx");
    nets::onnx::save_onnx(m, file);
    OnnxPolicy onnx(file);
    EXPECT_EQ(onnx.contract().command_categories, 4);
    NetPolicy net(std::move(m), "net");
    Observation obs = frame_observation(30, 32, 1, 3);
    double spread = 0;
    std::vector<float> first;
    for (std::uint8_t c = 0; c < 4; ++c) {
      obs.command = c;
      const Action a = onnx.act(obs, {});
      const Action b = net.act(obs, {});
      EXPECT_NEAR(a.curvature_per_m, b.curvature_per_m, 1e-6) << arch << " command " << int(c);
      ASSERT_EQ(a.activations.size(), b.activations.size());
      for (std::size_t i = 0; i < a.activations.size(); ++i)
        EXPECT_NEAR(a.activations[i], b.activations[i], 1e-5) << arch << " command " << int(c);
      if (c == 0) first = b.activations;
      for (std::size_t i = 0; i < first.size(); ++i)
        spread = std::max(spread, double(std::abs(b.activations[i] - first[i])));
    }
    EXPECT_GT(spread, 1e-4) << arch << ": the command changes nothing";
    // A model of 4 categories (made before the lane changes) hears follow-lane for codes 4
    // and 5; a code beyond the route commands is an error.
    obs.command = 0;
    const Action follow_net = net.act(obs, {}), follow_onnx = onnx.act(obs, {});
    for (std::uint8_t code : {std::uint8_t{4}, std::uint8_t{5}}) {
      obs.command = code;
      EXPECT_EQ(net.act(obs, {}).curvature_per_m, follow_net.curvature_per_m) << arch;
      EXPECT_EQ(onnx.act(obs, {}).curvature_per_m, follow_onnx.curvature_per_m) << arch;
    }
    obs.command = 6;
    EXPECT_THROW(onnx.act(obs, {}), Error);
    EXPECT_THROW(net.act(obs, {}), Error);
  }
}

TEST(OnnxPolicy, ACommandInputOfTheWrongShapeIsOneError) {
  ScratchDir dir("onnx-command-bad");
  nets::Model m = nets::make_model(nets::expand_architecture("mlp:K=4", "t"),
                                   nets::HeadKind::kBins, {}, {}, 8, "t");
  std::vector<std::uint8_t> bytes = nets::onnx::export_onnx(m);
  nets::onnx::GraphInfo info = nets::onnx::read_graph_info(bytes, "x.onnx");
  info.inputs[1].dims = {-1, 3};
  EXPECT_NE(std::string([&] {
              try {
                read_onnx_contract(info, "x.onnx");
              } catch (const Error& e) {
                return std::string(e.what());
              }
              return std::string();
            }())
                .find("the input 'command' has shape [?, 3]"),
            std::string::npos);
  info.inputs[1].name = "route";
  EXPECT_THROW(read_onnx_contract(info, "x.onnx"), Error);
}

TEST(NetPolicyCommand, ASixCategoryModelHearsTheLaneChanges) {
  ScratchDir dir("onnx-command-six");
  nets::Model m = nets::make_model(nets::expand_architecture("cnn:B=6", "t"),
                                   nets::HeadKind::kBins, {}, {}, 8, "t");
  for (float& p : m.net.params()) p = p == 0.0f ? 0.05f : p;
  const fs::path file = dir.file("six.onnx");
  nets::onnx::save_onnx(m, file);
  OnnxPolicy onnx(file);
  EXPECT_EQ(onnx.contract().command_categories, 6);
  NetPolicy net(std::move(m), "six.alv");
  Observation obs = frame_observation(30, 32, 1, 3);
  obs.command = 0;
  const Action follow = net.act(obs, {});
  for (std::uint8_t code : {std::uint8_t{4}, std::uint8_t{5}}) {
    obs.command = code;
    const Action a = net.act(obs, {});
    EXPECT_NEAR(onnx.act(obs, {}).curvature_per_m, a.curvature_per_m, 1e-6);
    double spread = 0;
    for (std::size_t i = 0; i < a.activations.size(); ++i)
      spread = std::max(spread, double(std::abs(a.activations[i] - follow.activations[i])));
    EXPECT_GT(spread, 1e-4) << "command " << int(code) << " reads follow-lane's head";
  }
}

TEST(NetPolicyCommand, AModelOfAnotherCategoryCountIsRefusedNamingIt) {
  nets::Model m = nets::make_model("in 1x30x32 | cond 3 | fc 5 sigmoid | fc 30",
                                   nets::HeadKind::kBins, {}, {}, 8, "t");
  try {
    NetPolicy p(std::move(m), "three.alv");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("three.alv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("3 categories"), std::string::npos);
  }
}

}  // namespace
}  // namespace alvinn::drive
