#pragma once
// A network that drives: a nets::Model (loaded from a model file) maps the camera frame to a
// steering curvature, decoded deterministically or sampled from its output distribution.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "drive/drivers/policy.h"

namespace alvinn::nets {
struct Model;
}

namespace alvinn::drive {

// How a network policy turns its output into a curvature.
enum class ActMode { kDecode, kSample };

// Drives from Observation::frame (and, for a model with a conditioning input of 4
// categories, Observation::command: the route command), never the true state. Owns its
// model and a batch-1 workspace sized once; act() allocates nothing after construction.
class NetPolicy : public Policy {
 public:
  // Loads `model_file` (throws alvinn::Error naming the file when it is missing or bad).
  explicit NetPolicy(const std::filesystem::path& model_file, ActMode mode = ActMode::kDecode);
  // Takes an in-memory model; `name` is what name() reports. Throws alvinn::Error for a model
  // whose conditioning input is not the 4 route commands.
  NetPolicy(nets::Model model, std::string name, ActMode mode = ActMode::kDecode);
  ~NetPolicy() override;
  NetPolicy(NetPolicy&&) noexcept;

  // Throws alvinn::Error when the frame's size or channels differ from the model's input.
  Action act(const Observation& obs, const PolicyContext& ctx) override;
  void reset(std::uint64_t seed) override;
  std::string name() const override;
  const nets::Model& model() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace alvinn::drive
