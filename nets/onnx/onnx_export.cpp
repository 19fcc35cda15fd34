// The ONNX writer: a Model's layers as ONNX nodes, its weights as initializers, its output
// layout as metadata (nets/onnx/onnx_model.h).

#include <charconv>
#include <functional>
#include <cstring>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/text_file.h"
#include "nets/activations.h"
#include "nets/conditioning.h"
#include "nets/conv2d.h"
#include "nets/dense.h"
#include "nets/onnx/onnx_ir.h"
#include "nets/onnx/onnx_model.h"
#include "nets/onnx/protobuf.h"

namespace alvinn::nets::onnx {
namespace {

// The shortest text that reads back (strtof) to exactly v.
std::string float_text(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

ProtoWriter tensor(const std::string& name, const std::vector<std::int64_t>& dims,
                   std::span<const float> values) {
  ProtoWriter t;
  for (std::int64_t d : dims) t.varint(ir::kTensorDims, d);
  t.varint(ir::kTensorDataType, ir::kFloat);
  t.string(ir::kTensorName, name);
  // raw_data is little-endian float32, as on x86-64.
  std::vector<std::uint8_t> raw(values.size() * sizeof(float));
  if (!values.empty()) std::memcpy(raw.data(), values.data(), raw.size());
  t.bytes(ir::kTensorRawData, raw);
  return t;
}

ProtoWriter value_info(const std::string& name, const std::vector<std::int64_t>& dims,
                       const char* symbolic_batch) {
  ProtoWriter shape;
  for (std::size_t i = 0; i < dims.size(); ++i) {
    ProtoWriter dim;
    if (i == 0 && symbolic_batch) {
      dim.string(ir::kDimParam, symbolic_batch);
    } else {
      dim.varint(ir::kDimValue, dims[i]);
    }
    shape.message(ir::kShapeDim, dim);
  }
  ProtoWriter tensor_type;
  tensor_type.varint(ir::kTensorTypeElemType, ir::kFloat);
  tensor_type.message(ir::kTensorTypeShape, shape);
  ProtoWriter type;
  type.message(ir::kTypeTensor, tensor_type);
  ProtoWriter v;
  v.string(ir::kValueName, name);
  v.message(ir::kValueType, type);
  return v;
}

ProtoWriter int_attr(const char* name, std::int64_t value) {
  ProtoWriter a;
  a.string(ir::kAttrName, name);
  a.varint(ir::kAttrI, value);
  a.varint(ir::kAttrType, ir::kAttrTypeInt);
  return a;
}

ProtoWriter ints_attr(const char* name, const std::vector<std::int64_t>& values) {
  ProtoWriter a;
  a.string(ir::kAttrName, name);
  // onnx.proto is proto2: repeated scalars unpacked (every parser takes both forms).
  for (std::int64_t v : values) a.varint(ir::kAttrInts, v);
  a.varint(ir::kAttrType, ir::kAttrTypeInts);
  return a;
}

// Builds the graph node by node; each node's output is a new value named after the node, and
// the last node's output is the graph's output.
class GraphBuilder {
 public:
  // Adds a node reading `inputs` and returns its output's name.
  std::string node(const char* op, std::vector<std::string> inputs,
                   std::vector<ProtoWriter> attrs = {}) {
    const std::string out = std::string(op) + "_" + std::to_string(nodes_.size());
    nodes_.push_back({op, std::move(inputs), out, std::move(attrs)});
    return out;
  }
  // Adds Flatten(axis 1): [N, C, H, W] to [N, C·H·W] in NCHW order.
  std::string flatten(const std::string& x) {
    std::vector<ProtoWriter> attrs;
    attrs.push_back(int_attr("axis", 1));
    return node("Flatten", {x}, std::move(attrs));
  }
  // Adds an initializer and returns its name.
  std::string constant(const std::string& name, const std::vector<std::int64_t>& dims,
                       std::span<const float> values) {
    initializers_.push_back(tensor(name, dims, values));
    return name;
  }
  // Declares a second graph input after the first, of fixed dims.
  void add_input(const std::string& name, const std::vector<std::int64_t>& dims) {
    extra_inputs_.push_back(value_info(name, dims, nullptr));
  }
  // The graph: the last node's output is named `output` (of output_dims, batch symbolic).
  ProtoWriter finish(const std::string& input, const std::vector<std::int64_t>& input_dims,
                     const std::string& output, const std::vector<std::int64_t>& output_dims) {
    ALVINN_CHECK(!nodes_.empty());
    const std::string last = nodes_.back().output;
    nodes_.back().output = output;
    ProtoWriter g;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const Node& nd = nodes_[i];
      ProtoWriter n;
      for (const auto& in : nd.inputs) n.string(ir::kNodeInput, in == last ? output : in);
      n.string(ir::kNodeOutput, nd.output);
      n.string(ir::kNodeName, "node_" + std::to_string(i));
      n.string(ir::kNodeOpType, nd.op);
      for (const auto& a : nd.attrs) n.message(ir::kNodeAttribute, a);
      g.message(ir::kGraphNode, n);
    }
    g.string(ir::kGraphName, "alvinn");
    for (const auto& t : initializers_) g.message(ir::kGraphInitializer, t);
    g.message(ir::kGraphInput, value_info(input, input_dims, "N"));
    for (const auto& v : extra_inputs_) g.message(ir::kGraphInput, v);
    g.message(ir::kGraphOutput, value_info(output, output_dims, "N"));
    return g;
  }

 private:
  struct Node {
    std::string op;
    std::vector<std::string> inputs;
    std::string output;
    std::vector<ProtoWriter> attrs;
  };
  std::vector<Node> nodes_;
  std::vector<ProtoWriter> initializers_;
  std::vector<ProtoWriter> extra_inputs_;
};

// Gemm(x, B) with a constant 0/1 matrix B [rows, cols] (B[r][c] = pick(r, c)) and a zero
// bias: sums and copies that are exact in float (x·1 plus zeros). Stored as Bᵀ with transB = 1,
// the layout Dense's Gemms use (OpenCV 4.6 reads a constant B that way).
std::string constant_gemm(GraphBuilder& g, const std::string& x, const std::string& name,
                          std::int64_t rows, std::int64_t cols,
                          const std::function<bool(std::int64_t, std::int64_t)>& pick) {
  std::vector<float> bt(static_cast<std::size_t>(rows * cols), 0.0f);
  for (std::int64_t r = 0; r < rows; ++r)
    for (std::int64_t c = 0; c < cols; ++c)
      if (pick(r, c)) bt[static_cast<std::size_t>(c * rows + r)] = 1.0f;
  const std::vector<float> zero(static_cast<std::size_t>(cols), 0.0f);
  const auto bm = g.constant(name, {cols, rows}, bt);
  const auto bias = g.constant(name + "_zero", {cols}, zero);
  std::vector<ProtoWriter> attrs;
  attrs.push_back(int_attr("transB", 1));
  return g.node("Gemm", {x, bm, bias}, std::move(attrs));
}

}  // namespace

const FileKind kOnnxFileKind = {"ONNX file", [](const std::filesystem::path& p) {
                                  const std::string head = file_head(p, 2);
                                  // Field 1 (ir_version) as a varint: 0x08, then 1..127.
                                  return head.size() == 2 && head[0] == 0x08 && head[1] > 0;
                                }};

std::vector<std::uint8_t> export_onnx(const Model& model) {
  const InputSpec& in = model.input;
  const std::int64_t c = in.channels, h = in.height, w = in.width;
  GraphBuilder g;
  std::string x = "frames";
  // Input normalisation, exactly as normalise_frames: (pixel − mean) · scale.
  if (in.per_pixel()) {
    // [C, H, W], broadcast over the batch. ([1, C, H, W] is the same in ONNX, but OpenCV 4.6
    // then takes it for an elementwise layer of batch 1 and refuses batches of more.)
    const auto mean = g.constant("input_mean", {c, h, w}, in.pixel_mean);
    const auto scale = g.constant("input_scale", {c, h, w}, in.pixel_scale);
    x = g.node("Sub", {x, mean});
    x = g.node("Mul", {x, scale});
  } else {
    const float m = in.mean, s = in.scale;
    const auto mean = g.constant("input_mean", {1}, std::span<const float>(&m, 1));
    const auto scale = g.constant("input_scale", {1}, std::span<const float>(&s, 1));
    x = g.node("Sub", {x, mean});
    x = g.node("Mul", {x, scale});
  }
  int rank = 4;
  const Network& net = model.net;
  for (std::size_t i = 0; i < net.layer_count(); ++i) {
    const Layer& layer = net.layer(i);
    const std::string prefix = "layer" + std::to_string(i);
    const std::span<const float> p = layer.params();
    if (const auto* conv = dynamic_cast<const Conv2d*>(&layer)) {
      const ConvGeometry& cg = conv->geometry();
      const std::size_t wn = static_cast<std::size_t>(cg.out_c) * cg.col_rows();
      const auto wt =
          g.constant(prefix + "_weight", {cg.out_c, cg.in_c, cg.kernel_h, cg.kernel_w},
                     p.subspan(0, wn));
      const auto b = g.constant(prefix + "_bias", {cg.out_c}, p.subspan(wn));
      std::vector<ProtoWriter> attrs;
      attrs.push_back(ints_attr("kernel_shape", {cg.kernel_h, cg.kernel_w}));
      attrs.push_back(ints_attr("strides", {cg.stride_h, cg.stride_w}));
      attrs.push_back(ints_attr("pads", {cg.pad_h, cg.pad_w, cg.pad_h, cg.pad_w}));
      attrs.push_back(ints_attr("dilations", {1, 1}));
      attrs.push_back(int_attr("group", 1));
      x = g.node("Conv", {x, wt, b}, std::move(attrs));
      if (conv->ends_in_relu()) x = g.node("Relu", {x});
      rank = 4;
    } else if (const auto* dense = dynamic_cast<const Dense*>(&layer)) {
      const std::int64_t outputs = dense->output_shape().c;
      const std::int64_t inputs = static_cast<std::int64_t>(p.size()) / outputs - 1;
      ALVINN_CHECK(outputs * (inputs + 1) == static_cast<std::int64_t>(p.size()));
      // Dense reads its input flat in NCHW order, which is ONNX's Flatten(axis 1).
      if (rank != 2) x = g.flatten(x);
      const auto wt = g.constant(prefix + "_weight", {outputs, inputs},
                                 p.subspan(0, static_cast<std::size_t>(outputs * inputs)));
      const auto b = g.constant(prefix + "_bias", {outputs},
                                p.subspan(static_cast<std::size_t>(outputs * inputs)));
      std::vector<ProtoWriter> attrs;
      attrs.push_back(int_attr("transB", 1));
      x = g.node("Gemm", {x, wt, b}, std::move(attrs));
      if (dense->ends_in_relu()) x = g.node("Relu", {x});
      rank = 2;
    } else if (const auto* act = dynamic_cast<const ActivationLayer*>(&layer)) {
      switch (act->kind()) {
        case ActivationKind::kRelu: x = g.node("Relu", {x}); break;
        case ActivationKind::kTanh: x = g.node("Tanh", {x}); break;
        case ActivationKind::kSigmoid: x = g.node("Sigmoid", {x}); break;
      }
    } else if (const auto* cond = dynamic_cast<const ConditionConcat*>(&layer)) {
      // [features, one-hot command] as two constant 0/1 Gemms that place the F features and
      // the K command values into F + K columns, and their Add: exact (x·1 plus zeros), and
      // OpenCV 4.6 runs it (its Concat of a graph input and a computed value fails to import).
      if (rank != 2) x = g.flatten(x);
      const std::int64_t k = cond->condition_categories();
      const std::int64_t f = cond->output_shape().c - k;
      const std::string features = constant_gemm(
          g, x, prefix + "_place_features", f, f + k,
          [](std::int64_t r, std::int64_t c) { return c == r; });
      const std::string command = constant_gemm(
          g, kCommandInputName, prefix + "_place_command", k, f + k,
          [f](std::int64_t r, std::int64_t c) { return c == f + r; });
      x = g.node("Add", {features, command});
      rank = 2;
    } else if (const auto* sel = dynamic_cast<const ConditionSelect*>(&layer)) {
      // The command's head of K heads of M values: the one-hot widened to a mask of the K·M
      // inputs (a constant 0/1 Gemm), the inputs masked (Mul), the K blocks summed into M (a
      // constant 0/1 Gemm). Only operators OpenCV 4.6 runs, and exact: x·1 + zeros.
      if (rank != 2) x = g.flatten(x);
      const std::int64_t k = sel->condition_categories();
      const std::int64_t m = sel->output_shape().c;
      const std::string mask = constant_gemm(g, kCommandInputName, prefix + "_widen", k, k * m,
                                             [m](std::int64_t r, std::int64_t c) { return c / m == r; });
      x = g.node("Mul", {x, mask});
      x = constant_gemm(g, x, prefix + "_sum", k * m, m,
                        [m](std::int64_t r, std::int64_t c) { return r % m == c; });
      rank = 2;
    } else if (dynamic_cast<const Flatten*>(&layer)) {
      if (rank != 2) x = g.flatten(x);
      rank = 2;
    } else {
      ALVINN_CHECK_MSG(false, "export_onnx: a layer kind the ONNX writer does not know");
    }
  }
  const std::int64_t k = net.output_shape().size();
  if (rank != 2) x = g.flatten(x);
  const int categories = net.condition_categories();
  // Declared [1, K], not [N, K]: OpenCV 4.6's importer mishandles a second input of symbolic
  // batch (its shapes of the two paths disagree: "Inconsistent shape", or an assertion in
  // total() at the first forward of a batch > 1); with [1, K] it runs batches of N frames and N
  // command rows, and for ONNX's broadcasting a [1, K] command is one command for every frame.
  if (categories > 0) g.add_input(kCommandInputName, {1, categories});
  const ProtoWriter graph = g.finish("frames", {-1, c, h, w}, "outputs", {-1, k});

  ProtoWriter m;
  m.varint(ir::kModelIrVersion, ir::kIrVersion);
  m.string(ir::kModelProducerName, "alvinn");
  m.string(ir::kModelProducerVersion, ALVINN_VERSION);
  m.string(ir::kModelDocString,
           "An alvinn steering network: frames [N, C, H, W] of raw pixel values 0..255 in, "
           "outputs [N, K] out; metadata_props say what the outputs mean (docs/ONNX.md).");
  m.message(ir::kModelGraph, graph);
  ProtoWriter opset;
  opset.string(ir::kOpsetDomain, "");
  opset.varint(ir::kOpsetVersion, ir::kOpsetVersionWritten);
  m.message(ir::kModelOpsetImport, opset);

  const BinLayout& bins = model.bins;
  std::string centres;
  for (int i = 0; i < bins.count; ++i) {
    if (i) centres += ",";
    centres += float_text(bins.centre_per_m(i));
  }
  std::vector<std::pair<std::string, std::string>> meta = {
      {kKeyContract, "1"},
      {kKeyHead, head_name(model.head)},
      {kKeyBinCount, std::to_string(bins.count)},
      {kKeyKappaMax, float_text(bins.kappa_max_per_m)},
      {kKeySigma, float_text(bins.sigma_bins)},
      {kKeyCentres, centres},
      {kKeyDecode, "gaussian_fit"},
      {kKeyInputScaling, "raw_0_255"},
      {kKeyInputColour, in.channels == 3 ? "rgb" : "gray"},
      {kKeyCommand, categories > 0 ? "one_hot_" + std::to_string(categories) : "none"},
      {kKeyArchitecture, model.architecture},
  };
  if (!bins.uniform()) meta.emplace_back(kKeyWarpKnee, float_text(bins.warp_knee_per_m));
  for (const auto& [key, value] : meta) {
    ProtoWriter e;
    e.string(ir::kEntryKey, key);
    e.string(ir::kEntryValue, value);
    m.message(ir::kModelMetadataProps, e);
  }
  return m.data();
}

void save_onnx(const Model& model, const std::filesystem::path& path) {
  write_file_atomically(path, std::span<const std::uint8_t>(export_onnx(model)));
}

}  // namespace alvinn::nets::onnx
