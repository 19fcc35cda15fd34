#include "drive/drivers/net_policy.h"

#include <algorithm>
#include <span>
#include <vector>

#include "common/error.h"
#include "drive/world/route_commands.h"
#include "nets/acting.h"
#include "nets/model.h"
#include "nets/model_file.h"

namespace alvinn::drive {

struct NetPolicy::State {
  nets::Model model;
  std::string name;
  ActMode mode;
  nets::Workspace ws;
  nets::SteeringSampler sampler{1};
  std::vector<std::uint8_t> chw;  // the frame reordered to CHW (multi-channel input only)
  std::vector<float> probs;       // softmax of the output (bins head)

  State(nets::Model m, std::string n, ActMode md)
      : model(std::move(m)), name(std::move(n)), mode(md) {
    ws.prepare(model.net, 1);
    chw.resize(static_cast<std::size_t>(model.input.shape().size()));
    probs.resize(static_cast<std::size_t>(model.net.output_shape().size()));
  }
};

NetPolicy::NetPolicy(const std::filesystem::path& model_file, ActMode mode)
    : NetPolicy(nets::load_model(model_file), model_file.filename().string(), mode) {}

NetPolicy::NetPolicy(nets::Model model, std::string name, ActMode mode) {
  const int k = model.net.condition_categories();
  if (k != 0 && k != kRouteCommandCount && k != kJunctionCommandCount) {
    throw Error(name, "the model takes a conditioning input of " + std::to_string(k) +
                          " categories, but a route command is one of " +
                          std::to_string(kRouteCommandCount) +
                          " (follow-lane, left, right, straight, change lane left / right) or, "
                          "for models made before the lane changes, of " +
                          std::to_string(kJunctionCommandCount));
  }
  state_ = std::make_unique<State>(std::move(model), std::move(name), mode);
}

NetPolicy::~NetPolicy() = default;
NetPolicy::NetPolicy(NetPolicy&&) noexcept = default;

Action NetPolicy::act(const Observation& obs, const PolicyContext& /*ctx*/) {
  State& s = *state_;
  const nets::InputSpec& in = s.model.input;
  const Frame& f = obs.frame;
  if (f.rows != in.height || f.cols != in.width || f.channels != in.channels ||
      f.pixels.size() != s.chw.size()) {
    throw Error(s.name, "the camera frame is " + std::to_string(f.rows) + "x" +
                            std::to_string(f.cols) + "x" + std::to_string(f.channels) +
                            " but the model takes " + std::to_string(in.height) + "x" +
                            std::to_string(in.width) + "x" + std::to_string(in.channels));
  }
  const std::uint8_t* pixels = f.pixels.data();
  if (in.channels > 1) {
    // Frames interleave channels (HWC); the model takes planes (CHW).
    const int hw = in.height * in.width;
    for (int p = 0; p < hw; ++p) {
      for (int c = 0; c < in.channels; ++c) s.chw[c * hw + p] = pixels[p * in.channels + c];
    }
    pixels = s.chw.data();
  }
  nets::normalise_frames(in, pixels, 1, s.ws.input());
  // A command-conditioned model hears the route command (RouteCommand codes, checked: a code
  // beyond them would silently read as no command).
  if (s.model.net.condition_categories() > 0) {
    if (obs.command >= kRouteCommandCount) {
      throw Error(s.name, "route command " + std::to_string(obs.command) + " is not one of 0.." +
                              std::to_string(kRouteCommandCount - 1));
    }
    // A model of 4 categories hears follow-lane for the lane changes (what it was trained on).
    s.ws.condition()[0] = command_for_categories(obs.command, s.model.net.condition_categories());
  }
  s.model.net.forward(s.ws);
  const std::span<const float> out(s.ws.output().data(), s.ws.output().sample_size());

  Action a;
  a.who = Driver::kLearner;
  a.curvature_per_m = s.mode == ActMode::kSample
                          ? s.sampler.sample(s.model.head, s.model.bins, out)
                          : nets::decode_curvature(s.model.head, s.model.bins, out);
  if (s.model.head == nets::HeadKind::kBins) {
    nets::softmax(out, s.probs);
    a.activations.assign(s.probs.begin(), s.probs.end());
  } else {
    a.activations.assign(out.begin(), out.end());
  }
  return a;
}

void NetPolicy::reset(std::uint64_t seed) { state_->sampler = nets::SteeringSampler(seed); }

std::string NetPolicy::name() const { return state_->name; }

const nets::Model& NetPolicy::model() const { return state_->model; }

}  // namespace alvinn::drive
