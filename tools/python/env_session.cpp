#include "tools/python/env_session.h"

#include <opencv2/imgproc.hpp>
#include <utility>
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

Reply EnvSession::observation(ObservationRecord record, json extra) {
  if (record.kind != ObservationRecord::kEnd) {
    // An observation's field beyond the record's fixed ones goes into `extra` (JSON, merged
    // into info by env.py): the fixed layout is for what every step needs.
    const drive::Sensed& s = runner_->sense();
    const drive::Frame& f = s.observation.frame;
    last_frame_.assign(f.pixels.begin(), f.pixels.end());
    rows_ = f.rows;
    cols_ = f.cols;
    channels_ = f.channels;
    record.expert_curvature_per_m = s.expert_curvature_per_m;
    record.lateral_offset_m = s.lateral_offset_m;
    record.heading_error_rad = s.heading_error_rad;
    record.step = static_cast<std::int64_t>(s.step);
    record.time_s = s.observation.time_s;
    record.speed_mps = s.observation.speed_mps;
    record.pose_x_m = s.ego.x;
    record.pose_y_m = s.ego.y;
    record.pose_heading_rad = s.ego.heading_rad;
    record.pose_speed_mps = s.ego.speed_mps;
    record.command = static_cast<std::uint8_t>(s.observation.command);
  }
  record.rows = rows_;
  record.cols = cols_;
  record.channels = channels_;
  const std::string extra_text = extra.empty() ? std::string() : extra.dump();
  record.extra_json_bytes = static_cast<std::uint32_t>(extra_text.size());
  Reply r;
  r.binary_header = kObservationHeader;
  r.payload.reserve(sizeof record + last_frame_.size() + extra_text.size());
  r.payload.append(reinterpret_cast<const char*>(&record), sizeof record);
  r.payload.append(last_frame_);
  r.payload.append(extra_text);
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
  if (runner_->done()) {
    // An episode over before its first step (a zero length): nothing to observe.
    throw Error("alvinn.Env", "the episode ended before its first step (" +
                                  runner_->end_reason() + "): check length_m / length_s");
  }
  return observation(ObservationRecord{}, json::object());
}

Reply EnvSession::step(double curvature_per_m) {
  if (!runner_ || ended_)
    throw Error("alvinn.Env", "step() without a running episode: call reset() first");
  const double before_m = runner_->metrics().distance_m;
  runner_->act(curvature_per_m);
  runner_->advance();
  const drive::Assessment& a = runner_->judge();
  ObservationRecord record;
  record.kind = ObservationRecord::kStep;
  record.distance_m = runner_->metrics().distance_m - before_m;
  record.judged_lateral_offset_m = a.lateral_offset_m;
  record.intervention = a.intervention;
  record.collision = a.collision;
  record.lane_departure = a.lane_departure;
  json extra = json::object();
  if (runner_->done()) {
    ended_ = true;
    record.kind = ObservationRecord::kEnd;
    json& episode = extra["episode"] = drive::metrics_to_json(runner_->metrics());
    episode["end_reason"] = runner_->end_reason();
    episode["route_length_m"] = runner_->route_length_m();
  }
  return observation(record, std::move(extra));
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
