#include "drive/drivers/onnx_policy.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <span>
#include <system_error>
#include <vector>

#include "common/error.h"
#include "drive/world/route_commands.h"
#include "nets/onnx/onnx_model.h"

namespace alvinn::drive {
namespace {

namespace onnx = nets::onnx;

std::string dims_text(const std::vector<std::int64_t>& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i) s += ", ";
    s += dims[i] < 0 ? "?" : std::to_string(dims[i]);
  }
  return s + "]";
}

// A metadata value parsed whole as T; alvinn::Error naming the key when it is missing (and
// required) or not a number.
template <typename T>
bool metadata_number(const onnx::GraphInfo& info, const char* key, T& out, bool required,
                     const std::string& source, const std::string& why) {
  const std::string* text = info.find(key);
  if (!text) {
    if (required) throw Error(source, "missing metadata '" + std::string(key) + "' (" + why + ")");
    return false;
  }
  T v{};
  const auto r = std::from_chars(text->data(), text->data() + text->size(), v);
  if (r.ec != std::errc() || r.ptr != text->data() + text->size())
    throw Error(source, "metadata '" + std::string(key) + "' is '" + *text + "', not a number");
  out = v;
  return true;
}

}  // namespace

OnnxContract read_onnx_contract(const onnx::GraphInfo& info, const std::string& source) {
  OnnxContract c;
  // The frames, and optionally the route command (an input named "command").
  std::size_t frames_at = 0;
  if (info.inputs.size() == 2) {
    std::size_t cmd_at = 2;
    for (std::size_t i = 0; i < 2; ++i)
      if (info.inputs[i].name == onnx::kCommandInputName) cmd_at = i;
    if (cmd_at == 2) {
      throw Error(source, "the graph has 2 inputs ('" + info.inputs[0].name + "', '" +
                              info.inputs[1].name + "'); the contract (docs/ONNX.md) is the "
                              "camera frames and, optionally, a second one named 'command'");
    }
    frames_at = 1 - cmd_at;
    const onnx::ValueInfo& ci = info.inputs[cmd_at];
    const auto& cd = ci.dims;
    if (ci.elem_type != 1 || !ci.has_shape || cd.size() != 2 || (cd[0] != -1 && cd[0] != 1) ||
        (cd[1] != kRouteCommandCount && cd[1] != kJunctionCommandCount)) {
      throw Error(source, "the input 'command' has shape " +
                              (ci.has_shape ? dims_text(cd) : std::string("(none declared)")) +
                              (ci.elem_type != 1 ? " and is not float32" : "") +
                              "; the contract is float32 [N or 1, 6] (or 4): the one-hot of the "
                              "route command (0 follow-lane, 1 left, 2 right, 3 straight, 4 change "
                              "lane left, 5 change lane right; a graph of 4 is given 0 for 4 and 5)");
    }
    c.command_categories = static_cast<int>(cd[1]);
    c.command_input = ci.name;
  } else if (info.inputs.size() != 1) {
    throw Error(source, "the graph has " + std::to_string(info.inputs.size()) +
                            " inputs; the contract (docs/ONNX.md) is the camera frames and, "
                            "optionally, the route command");
  }
  const onnx::ValueInfo& in = info.inputs[frames_at];
  c.frames_input = in.name;
  if (in.elem_type != 1)
    throw Error(source, "the input '" + in.name + "' is not float32 (ONNX element type " +
                            std::to_string(in.elem_type) + ")");
  const auto& d = in.dims;
  if (!in.has_shape || d.size() != 4 || (d[0] != -1 && d[0] != 1) || (d[1] != 1 && d[1] != 3) ||
      d[2] <= 0 || d[3] <= 0) {
    throw Error(source, "the input '" + in.name + "' has shape " +
                            (in.has_shape ? dims_text(d) : std::string("(none declared)")) +
                            "; the contract is [N or 1, C, H, W] with C = 1 (gray) or 3 (rgb) "
                            "and H, W fixed");
  }
  c.channels = static_cast<int>(d[1]);
  c.rows = static_cast<int>(d[2]);
  c.cols = static_cast<int>(d[3]);
  if (const std::string* scaling = info.find(onnx::kKeyInputScaling);
      scaling && *scaling != "raw_0_255") {
    throw Error(source, "metadata '" + std::string(onnx::kKeyInputScaling) + "' is '" + *scaling +
                            "'; the only input scaling is raw_0_255 (pixel values as floats)");
  }
  if (info.outputs.empty()) throw Error(source, "the graph has no outputs");

  const std::string* head = info.find(onnx::kKeyHead);
  const std::string head_name = head ? *head : "curvature";
  int expected = 1;
  if (head_name == "curvature") {
    c.curvature = true;
  } else if (head_name == "bins" || head_name == "regression" || head_name == "gaussian") {
    c.head = head_name == "bins"         ? nets::HeadKind::kBins
             : head_name == "regression" ? nets::HeadKind::kRegression
                                         : nets::HeadKind::kGaussian;
    const std::string why = "the " + head_name + " head needs the bin layout";
    metadata_number(info, onnx::kKeyKappaMax, c.bins.kappa_max_per_m, true, source, why);
    if (c.head == nets::HeadKind::kBins)
      metadata_number(info, onnx::kKeyBinCount, c.bins.count, true, source, why);
    metadata_number(info, onnx::kKeySigma, c.bins.sigma_bins, false, source, why);
    metadata_number(info, onnx::kKeyWarpKnee, c.bins.warp_knee_per_m, false, source, why);
    if (!c.bins.valid()) {
      throw Error(source, "the bin layout in the metadata is not valid (count " +
                              std::to_string(c.bins.count) + ", kappa_max " +
                              std::to_string(c.bins.kappa_max_per_m) + "; need 2.." +
                              std::to_string(kMaxBins) + " bins and kappa_max > 0)");
    }
    expected = nets::head_outputs(c.head, c.bins);
  } else {
    throw Error(source, "metadata '" + std::string(onnx::kKeyHead) + "' is '" + head_name +
                            "'; known heads: bins, curvature, regression, gaussian");
  }
  c.outputs = expected;
  // A declared output shape must hold the head's values per frame (the batch dimension
  // aside); an undeclared one is checked by running the graph.
  const onnx::ValueInfo& out = info.outputs.front();
  if (out.has_shape && !out.dims.empty()) {
    // [K] or [N, K, ...]: the values after the batch dimension.
    const std::size_t first = out.dims.size() == 1 ? 0 : 1;
    std::int64_t per_frame = 1;
    bool known = true;
    for (std::size_t i = first; i < out.dims.size(); ++i) {
      if (out.dims[i] < 0) known = false;
      per_frame *= out.dims[i];
    }
    if (known && per_frame != expected) {
      throw Error(source, "the output '" + out.name + "' has shape " + dims_text(out.dims) + " (" +
                              std::to_string(per_frame) + " values per frame) but the " +
                              head_name + " head needs " + std::to_string(expected) +
                              (head ? "" : " (no alvinn.head metadata: a plain curvature)"));
    }
  }
  return c;
}

struct OnnxPolicy::State {
  std::string source;
  std::string name;
  OnnxContract contract;
  cv::dnn::Net net;
  cv::Mat blob;               // 1 × C × H × W float: the frame's raw pixel values
  cv::Mat command;            // 1 × 4 float: the route command's one-hot (graphs that take it)
  std::vector<float> probs;   // softmax of the output (bins head)

  // Runs the graph on blob; the output row, checked to hold contract.outputs values.
  cv::Mat forward() {
    cv::Mat out;
    try {
      if (contract.command_categories > 0) {
        net.setInput(blob, contract.frames_input);
        net.setInput(command, contract.command_input);
      } else {
        net.setInput(blob);
      }
      out = net.forward();
    } catch (const cv::Exception& e) {
      throw Error(source, "OpenCV's DNN module cannot run the graph: " + e.msg);
    }
    if (out.type() != CV_32F || static_cast<int>(out.total()) != contract.outputs) {
      throw Error(source, "the graph outputs " + std::to_string(out.total()) +
                              " values per frame but its head needs " +
                              std::to_string(contract.outputs));
    }
    return out.isContinuous() ? out : out.clone();
  }
};

OnnxPolicy::OnnxPolicy(const std::filesystem::path& file) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.source = file.string();
  s.name = file.filename().string();
  s.contract = read_onnx_contract(onnx::read_graph_info_file(file), s.source);
  // One frame per control step runs on this thread: policies drive inside worker processes,
  // where OpenCV's threads would only compete with the other workers for the cores, and its
  // thread pool (TBB) does not survive the fork that starts a worker after the command line
  // checked the graph here. Sequential is also one summation order, so runs repeat exactly.
  cv::setNumThreads(1);
  try {
    s.net = cv::dnn::readNetFromONNX(s.source);
    s.net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    s.net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  } catch (const cv::Exception& e) {
    throw Error(s.source, "OpenCV's DNN module cannot load the graph: " + e.msg);
  }
  if (s.net.empty()) throw Error(s.source, "OpenCV's DNN module loaded an empty graph");
  const int shape[] = {1, s.contract.channels, s.contract.rows, s.contract.cols};
  s.blob.create(4, shape, CV_32F);
  s.blob.setTo(0);
  s.command = cv::Mat::zeros(1, std::max(1, s.contract.command_categories), CV_32F);
  if (s.contract.command_categories > 0) s.command.at<float>(0, 0) = 1.0f;
  s.forward();
  s.probs.resize(static_cast<std::size_t>(s.contract.outputs));
}

OnnxPolicy::~OnnxPolicy() = default;
OnnxPolicy::OnnxPolicy(OnnxPolicy&&) noexcept = default;

Action OnnxPolicy::act(const Observation& obs, const PolicyContext& /*ctx*/) {
  State& s = *state_;
  const OnnxContract& c = s.contract;
  const Frame& f = obs.frame;
  const int hw = c.rows * c.cols;
  if (f.rows != c.rows || f.cols != c.cols || f.channels != c.channels ||
      f.pixels.size() != static_cast<std::size_t>(hw * c.channels)) {
    throw Error(s.name, "the camera frame is " + std::to_string(f.rows) + "x" +
                            std::to_string(f.cols) + "x" + std::to_string(f.channels) +
                            " but the graph takes " + std::to_string(c.rows) + "x" +
                            std::to_string(c.cols) + "x" + std::to_string(c.channels));
  }
  // Frames interleave channels (HWC); the graph takes planes (CHW) of raw pixel values.
  float* x = s.blob.ptr<float>();
  for (int p = 0; p < hw; ++p)
    for (int ch = 0; ch < c.channels; ++ch) x[ch * hw + p] = f.pixels[p * c.channels + ch];
  if (c.command_categories > 0) {
    if (obs.command >= kRouteCommandCount) {
      throw Error(s.name, "route command " + std::to_string(obs.command) + " is not one of 0.." +
                              std::to_string(kRouteCommandCount - 1));
    }
    s.command.setTo(0);
    s.command.at<float>(0, command_for_categories(obs.command, c.command_categories)) = 1.0f;
  }
  const cv::Mat out = s.forward();
  const std::span<const float> y(out.ptr<float>(), static_cast<std::size_t>(c.outputs));
  for (float v : y)
    if (!std::isfinite(v)) throw Error(s.source, "the graph output a value that is not finite");

  Action a;
  a.who = Driver::kLearner;
  if (c.curvature) {
    a.curvature_per_m = y[0];
    a.activations.assign(y.begin(), y.end());
    return a;
  }
  a.curvature_per_m = nets::decode_curvature(c.head, c.bins, y);
  if (c.head == nets::HeadKind::kBins) {
    nets::softmax(y, s.probs);
    a.activations.assign(s.probs.begin(), s.probs.end());
  } else {
    a.activations.assign(y.begin(), y.end());
  }
  return a;
}

std::string OnnxPolicy::name() const { return state_->name; }

const OnnxContract& OnnxPolicy::contract() const { return state_->contract; }

}  // namespace alvinn::drive
