#pragma once
// ONNX files of models: the writer (`alvinn export --onnx`) and a reader of what a graph
// declares (inputs, outputs, metadata), for policies that drive from any ONNX file. The
// contract a policy graph keeps is docs/ONNX.md; the metadata keys are declared here.
//
// The graph a Model exports to (opset 13, float32, NCHW):
//   frames [N, C, H, W]  raw pixel values 0..255 (gray: C = 1; rgb: C = 3 planes), N free
//   → Sub(mean), Mul(scale)          the model's InputSpec: scalars, or per-pixel [C, H, W]
//   → Conv / Gemm (+ Relu, Tanh, Sigmoid, Flatten) as the architecture says (nets/arch.h);
//     a Gemm reads its input flattened in NCHW order, as Dense does
//   → outputs [N, K]     the network's outputs (logits for the bins head)
// A model with a conditioning input of K categories has a second input command [N, K]
// (one-hot float rows): "cond K" places the features and it side by side (constant 0/1 Gemms,
// Add), "select K" a mask of the K heads from it
// (constant 0/1 Gemm, Mul) and the heads' sum (constant 0/1 Gemm).
// and metadata_props say what the outputs mean (kKey* below).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/output_files.h"
#include "nets/model.h"

namespace alvinn::nets::onnx {

// Metadata keys (graph-level metadata_props of the ModelProto).
inline constexpr const char* kKeyContract = "alvinn.contract";  // "1": docs/ONNX.md's version
// "bins" (K logits over steering bins), "regression" (1 output, curvature / κmax),
// "gaussian" (2 outputs: μ / κmax, log σ²), "curvature" (1 output, curvature [1/m]).
inline constexpr const char* kKeyHead = "alvinn.head";
inline constexpr const char* kKeyBinCount = "alvinn.bins.count";
inline constexpr const char* kKeyKappaMax = "alvinn.bins.kappa_max_per_m";  // [1/m]
inline constexpr const char* kKeySigma = "alvinn.bins.sigma_bins";          // [bins]
inline constexpr const char* kKeyCentres = "alvinn.bins.centres_per_m";     // comma list [1/m]
// Knee of the asinh bin warp [1/m] (common/steering_bins.h); only for warped bins, absent =
// uniform.
inline constexpr const char* kKeyWarpKnee = "alvinn.bins.warp_knee_per_m";
inline constexpr const char* kKeyDecode = "alvinn.bins.decode";             // "gaussian_fit"
inline constexpr const char* kKeyInputScaling = "alvinn.input.scaling";     // "raw_0_255"
inline constexpr const char* kKeyInputColour = "alvinn.input.colour";       // "gray" | "rgb"
// "none", or "one_hot_K": the graph has a second input kCommandInputName, float32 [N, K], each
// row the one-hot of the sample's conditioning category (a model with "cond K"/"select K").
inline constexpr const char* kKeyCommand = "alvinn.command_input";
inline constexpr const char* kCommandInputName = "command";
inline constexpr const char* kKeyArchitecture = "alvinn.architecture";      // nets/arch.h text

// ONNX files as an output kind (common/output_files.h): a ModelProto that begins with its
// ir_version, as every ONNX writer's files do, so `export -o` replaces an ONNX file but never,
// say, a model file.
extern const FileKind kOnnxFileKind;

// The ONNX image of a model (ModelProto bytes). Every layer kind the architecture grammar
// has is written; a layer this writer does not know is a bug (checked).
std::vector<std::uint8_t> export_onnx(const Model& model);

// Writes export_onnx(model) atomically to path (common/text_file.h). Throws
// alvinn::Error(path, problem) when it cannot be written.
void save_onnx(const Model& model, const std::filesystem::path& path);

// One graph input or output: its name, element type (1 = float) and dimensions (−1 for a
// symbolic or missing dimension; empty when the file gives no shape).
struct ValueInfo {
  std::string name;
  int elem_type = 0;
  std::vector<std::int64_t> dims;
  bool has_shape = false;
};

// What a graph declares: its real inputs (initializers excluded), outputs, node count and
// metadata, and the default domain's opset.
struct GraphInfo {
  std::int64_t ir_version = 0;
  std::int64_t opset = 0;
  std::vector<ValueInfo> inputs;
  std::vector<ValueInfo> outputs;
  int node_count = 0;
  std::vector<std::pair<std::string, std::string>> metadata;
  // The value of metadata key, or nullptr.
  const std::string* find(const std::string& key) const;
};

// Reads a ModelProto image's declarations. Anything that is not a protobuf message holding a
// graph throws alvinn::Error(source, "not an ONNX file (...)").
GraphInfo read_graph_info(std::span<const std::uint8_t> bytes, const std::string& source);

// The same for a file; a missing or unreadable file throws alvinn::Error(path, problem).
GraphInfo read_graph_info_file(const std::filesystem::path& path);

}  // namespace alvinn::nets::onnx
