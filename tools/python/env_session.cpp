#include "tools/python/env_session.h"

#include <opencv2/imgproc.hpp>
#include <vector>

#include "common/error.h"
#include "datasets/video_composer.h"
#include "drive/camera/model_camera.h"
#include "drive/episodes/stats.h"
#include "drive/episodes/vehicle.h"
#include "nets/model_file.h"

namespace alvinn::python {
namespace {

using nlohmann::json;

// The camera of `spec`: null (the default camera), a model file (that model's camera), or an
// object of CameraConfig fields; every unknown key and bad value is reported at once.
render::CameraConfig parse_camera(const json& spec) {
  render::CameraConfig c;
  if (spec.is_null()) return c;
  if (spec.is_string()) {
    const std::string path = spec.get<std::string>();
    return drive::camera_for_model(nets::load_model(path), path);
  }
  if (!spec.is_object())
    throw Error("camera", "must be None, a model file (.alv) or a dict of camera settings");
  std::vector<std::string> problems;
  for (const auto& [key, value] : spec.items()) {
    const auto number = [&](double& field) {
      if (value.is_number()) field = value.get<double>();
      else problems.push_back(key + " must be a number");
    };
    const auto integer = [&](int& field) {
      if (value.is_number_integer()) field = value.get<int>();
      else problems.push_back(key + " must be an integer");
    };
    if (key == "height_m") number(c.height_m);
    else if (key == "pitch_down_deg") number(c.pitch_down_deg);
    else if (key == "hfov_deg") number(c.hfov_deg);
    else if (key == "forward_m") number(c.forward_m);
    else if (key == "left_m") number(c.left_m);
    else if (key == "rows") integer(c.rows);
    else if (key == "cols") integer(c.cols);
    else if (key == "supersample") integer(c.supersample);
    else if (key == "colour") {
      const std::string v = value.is_string() ? value.get<std::string>() : "";
      if (v == "gray") c.colour = render::ColourMode::kGray;
      else if (v == "rgb") c.colour = render::ColourMode::kRgb;
      else if (v == "blue") c.colour = render::ColourMode::kBlue;
      else problems.push_back("colour must be 'gray', 'rgb' or 'blue'");
    } else {
      problems.push_back("unknown key '" + key +
                         "' (height_m, pitch_down_deg, hfov_deg, forward_m, left_m, rows, cols, "
                         "supersample, colour)");
    }
  }
  if (!problems.empty()) {
    std::string text;
    for (const auto& p : problems) text += (text.empty() ? "" : "; ") + p;
    throw Error("camera", text);
  }
  render::validate(c, "camera");
  return c;
}

json pose_json(const drive::EgoPose& ego) {
  return {{"x_m", ego.x}, {"y_m", ego.y}, {"heading_rad", ego.heading_rad}, {"speed_mps", ego.speed_mps}};
}

}  // namespace

EnvSession::EnvSession(const json& config) {
  work_ = std::make_unique<tools::ScratchDir>("env");
  traffic_ = config.value("traffic", -1);
  length_m_ = config.value("length_m", -1.0);
  length_s_ = config.value("length_s", -1.0);
  record_ = config.value("render", false);
  const std::string net = config.value("net", "");
  if (!net.empty()) {
    scenario_ = drive::prepare_network_scenario(net, traffic_ >= 0 ? traffic_ : 30,
                                                config.value("seed", std::uint64_t{1}),
                                                work_->path());
  } else {
    scenario_ = drive::prepare_scenario(
        config.value("scenario", drive::default_scenario_name()), work_->path());
  }
  camera_ = parse_camera(config.contains("camera") ? config["camera"] : json());
}

EnvSession::~EnvSession() {
  composer_.reset();
  runner_.reset();  // the runner keeps references into the setup
  setup_.reset();
}

Reply EnvSession::describe() const {
  Reply r;
  const int channels = camera_.colour == render::ColourMode::kRgb ? 3 : 1;
  r.header["frame_shape"] = {camera_.rows, camera_.cols, channels};
  r.header["scenario"] = scenario_.name;
  r.header["max_curvature_per_m"] = drive::VehicleParams{}.max_curvature_per_m;
  r.header["control_hz"] = scenario_.control_hz;
  const BinLayout bins;  // the default layout (common/steering_bins.h), for bin actions
  r.header["bins"] = {{"count", bins.count}, {"kappa_max_per_m", bins.kappa_max_per_m}};
  return r;
}

Reply EnvSession::observation(Reply r) {
  const drive::Sensed& s = runner_->sense();
  const drive::Frame& f = s.observation.frame;
  last_frame_.assign(f.pixels.begin(), f.pixels.end());
  r.header["frame_shape"] = {f.rows, f.cols, f.channels};
  json& info = r.header["info"];
  info["expert_curvature_per_m"] = s.expert_curvature_per_m;
  info["lateral_offset_m"] = s.lateral_offset_m;
  info["heading_error_rad"] = s.heading_error_rad;
  info["step"] = s.step;
  info["time_s"] = s.observation.time_s;
  info["speed_mps"] = s.observation.speed_mps;
  info["command"] = s.observation.command;
  info["pose"] = pose_json(s.ego);
  r.payload = last_frame_;
  return r;
}

Reply EnvSession::reset(std::uint64_t seed) {
  composer_.reset();
  composed_ = 0;
  runner_.reset();
  setup_.reset();
  drive::EpisodeSpec spec;
  spec.scenario = &scenario_;
  spec.seed = seed;
  spec.camera = camera_;
  spec.length_m = length_m_;
  spec.length_s = length_s_;
  spec.traffic = traffic_;
  spec.record = record_;
  setup_ = std::make_unique<drive::EpisodeSetup>(std::move(spec));
  runner_ = std::make_unique<drive::EpisodeRunner>(scenario_, setup_->options());
  runner_->begin();
  ended_ = false;
  Reply r;
  if (runner_->done()) {
    // An episode over before its first step (a zero length): nothing to observe.
    throw Error("alvinn.Env", "the episode ended before its first step (" +
                                  runner_->end_reason() + "): check length_m / length_s");
  }
  r.header["info"] = json::object();
  return observation(std::move(r));
}

Reply EnvSession::step(double curvature_per_m) {
  if (!runner_ || ended_)
    throw Error("alvinn.Env", "step() without a running episode: call reset() first");
  const double before_m = runner_->metrics().distance_m;
  runner_->act(curvature_per_m);
  runner_->advance();
  const drive::Assessment& a = runner_->judge();
  Reply r;
  r.header["distance_m"] = runner_->metrics().distance_m - before_m;
  json step_info = {{"intervention", a.intervention},
                    {"collision", a.collision},
                    {"lane_departure", a.lane_departure},
                    {"judged_lateral_offset_m", a.lateral_offset_m}};
  if (runner_->done()) {
    ended_ = true;
    r.header["done"] = true;
    r.header["end_reason"] = runner_->end_reason();
    step_info["episode"] = drive::metrics_to_json(runner_->metrics());
    step_info["episode"]["end_reason"] = runner_->end_reason();
    step_info["episode"]["route_length_m"] = runner_->route_length_m();
    r.header["info"] = step_info;
    r.payload = last_frame_;
    return r;
  }
  r.header["done"] = false;
  r = observation(std::move(r));
  for (auto& [k, v] : step_info.items()) r.header["info"][k] = v;
  return r;
}

Reply EnvSession::render() {
  if (!record_)
    throw Error("alvinn.Env", "render() needs render_mode='rgb_array' when the Env is made");
  if (!setup_) throw Error("alvinn.Env", "render() before reset()");
  datasets::Episode& e = setup_->recording();
  if (e.steps() == 0) throw Error("alvinn.Env", "render() before the first step()");
  // One composer per episode, made at the first render (the recording has its map by then);
  // it draws the trail incrementally, so each step is composed once.
  if (!composer_) composer_ = std::make_unique<datasets::VideoComposer>(e, datasets::VideoLayout{});
  for (; composed_ < e.steps(); ++composed_) composer_->compose(composed_, bgr_);
  cv::Mat rgb;
  cv::cvtColor(bgr_, rgb, cv::COLOR_BGR2RGB);
  Reply r;
  r.header["frame_shape"] = {rgb.rows, rgb.cols, 3};
  r.payload.assign(reinterpret_cast<const char*>(rgb.data), rgb.total() * rgb.elemSize());
  return r;
}

}  // namespace alvinn::python
