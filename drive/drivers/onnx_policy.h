#pragma once
// A policy from any ONNX graph that keeps the contract of docs/ONNX.md (one float input
// [N or 1, C, H, W] of raw pixel values 0..255, C = 1 gray or 3 rgb; the first output holds
// steering bins' logits, a curvature, or another head the metadata names), run through
// OpenCV's DNN module. A model exported by `alvinn export --onnx` keeps it.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "drive/drivers/policy.h"
#include "nets/acting.h"
#include "nets/bins.h"

namespace alvinn::nets::onnx {
struct GraphInfo;
}

namespace alvinn::drive {

// What a graph promises, read from its declarations and metadata (checked against the
// contract by read_onnx_contract).
struct OnnxContract {
  int channels = 1, rows = 30, cols = 32;  // the frames it takes
  int outputs = 1;                         // values of its first output per frame
  // The output's meaning: a head of nets/acting.h, or a plain curvature [1/m].
  bool curvature = false;
  nets::HeadKind head = nets::HeadKind::kBins;
  nets::BinLayout bins;  // bins head: the layout; regression and gaussian: κmax
  std::string frames_input;    // the graph input's name for the frames
  // A graph with a second input named "command" (float [N or 1, 4], the route command's
  // one-hot, drive/world/route_commands.h codes): 4 and that input's name; else 0 and "".
  int command_categories = 0;
  std::string command_input;
};

// The contract of a graph's declarations, or alvinn::Error(source, problem) naming what
// breaks it: no or several frame inputs, a non-float input, an input that is not
// [N or 1, 1 or 3, H, W], an input scaling other than raw 0..255, an unknown head, missing or
// bad bin metadata where the outputs need it, a declared output size that is not the head's.
OnnxContract read_onnx_contract(const nets::onnx::GraphInfo& info, const std::string& source);

// Drives from Observation::frame (and Observation::command for a graph with a command
// input). Loads and checks the graph once (including one forward
// on a blank frame, so a graph whose run-time output size breaks the contract fails here, not
// mid-episode); act() then runs OpenCV's forward, which allocates its own buffers.
class OnnxPolicy : public Policy {
 public:
  // Reads, checks and loads `file`: alvinn::Error naming it when it is missing, not ONNX,
  // breaks the contract (read_onnx_contract) or is a graph OpenCV cannot run.
  explicit OnnxPolicy(const std::filesystem::path& file);
  ~OnnxPolicy() override;
  OnnxPolicy(OnnxPolicy&&) noexcept;

  // Throws alvinn::Error when the frame's size or channels differ from the graph's input, or
  // the graph outputs a value that is not finite.
  Action act(const Observation& obs, const PolicyContext& ctx) override;
  std::string name() const override;
  const OnnxContract& contract() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace alvinn::drive
