#include "drive/episodes/episode_factory.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/error.h"
#include "drive/camera/model_camera.h"
#include "drive/drivers/expert.h"
#include "drive/drivers/model_policy.h"
#include "drive/episodes/episode_recorder.h"
#include "drive/episodes/run_episode.h"
#include "nets/model.h"

namespace alvinn::drive {

struct EpisodeSetup::Parts {
  Expert expert;
  ModelPolicy learner;  // empty without a model file
  std::unique_ptr<BetaMixture> mixture;
  std::unique_ptr<EpisodeRecorder> recorder;
  std::unique_ptr<SteeringNoise> noise;
};

EpisodeSetup::EpisodeSetup(EpisodeSpec spec)
    : spec_(std::move(spec)), parts_(std::make_unique<Parts>()) {
  ALVINN_CHECK(spec_.scenario != nullptr);
  Parts& p = *parts_;
  const DriverChoice& d = spec_.driver;
  driver_ = &p.expert;
  if (!d.model_file.empty()) {
    p.learner = load_model_policy(d.model_file);
    if (d.beta <= 0.0) {
      driver_ = p.learner.policy.get();
    } else if (d.beta < 1.0) {
      p.mixture = std::make_unique<BetaMixture>(p.expert, *p.learner.policy, d.beta, spec_.seed);
      driver_ = p.mixture.get();
    }
  }
  std::optional<render::CameraConfig> camera = spec_.camera;
  if (!camera && (p.learner.policy || spec_.record)) {
    camera = p.learner.policy ? p.learner.camera : render::CameraConfig{};
  }
  if (camera) camera_ = std::make_unique<CameraSource>(*camera, SceneOptions{}, spec_.appearance);

  options_.seed = spec_.seed;
  options_.camera = camera_.get();
  options_.length_m = spec_.length_m;
  options_.length_s = spec_.length_s;
  options_.traffic_vehicles = spec_.traffic;
  options_.stuck_s = spec_.stuck_s;
  options_.keep_trajectory = spec_.keep_trajectory;
  if (spec_.noise_std_per_m > 0) {
    p.noise = std::make_unique<SteeringNoise>(spec_.noise_std_per_m, spec_.noise_tau_s, spec_.seed);
    options_.action_hook = p.noise.get();
  }
  if (spec_.record) {
    RecorderOptions ro;
    if (p.learner.bins) {
      ro.bins = *p.learner.bins;
    } else if (spec_.label_bins) {
      ro.bins = *spec_.label_bins;
    }
    // What `alvinn video` shows besides the frames: the road map, the traffic, the network's
    // output units (a few hundred kB per episode; training reads none of it).
    ro.keep_map = ro.keep_traffic = ro.keep_driver_output = true;
    if (spec_.recovery) {
      ro.camera = camera_.get();
      ro.shift_m = spec_.recovery->shift_m;
      for (double deg : spec_.recovery->yaw_deg) ro.yaw_rad.push_back(deg * M_PI / 180.0);
      ro.every_steps = spec_.recovery->every_steps;
    }
    p.recorder = std::make_unique<EpisodeRecorder>(ro);
  }
  if (p.recorder && spec_.observer) {
    options_.observer = [record = p.recorder->observer(),
                         extra = spec_.observer](const StepRecord& r) {
      record(r);
      extra(r);
    };
  } else if (p.recorder) {
    options_.observer = p.recorder->observer();
  } else {
    options_.observer = spec_.observer;
  }
}

std::string driver_label(const DriverChoice& driver, int dagger_iteration) {
  if (driver.model_file.empty()) return "expert";
  const std::string model = "model " + std::filesystem::path(driver.model_file).filename().string();
  if (dagger_iteration <= 0 && !(driver.beta > 0 && driver.beta < 1)) return model;
  char head[64];
  std::snprintf(head, sizeof head, "DAgger it %d  beta %.2f  ", dagger_iteration, driver.beta);
  return head + model;
}

EpisodeSetup::~EpisodeSetup() = default;

EpisodeResult EpisodeSetup::run() { return run_episode(*spec_.scenario, *driver_, options_); }

datasets::Episode& EpisodeSetup::recording() {
  ALVINN_CHECK_MSG(parts_->recorder != nullptr, "recording() of an episode not recorded");
  datasets::Episode& e = parts_->recorder->episode();
  const Scenario& s = *spec_.scenario;
  e.scenario = s.name;
  e.seed = spec_.seed;
  e.dagger_iteration = spec_.dagger_iteration;
  e.beta = spec_.driver.model_file.empty() ? 1.0 : spec_.driver.beta;
  e.driver = driver_label(spec_.driver, spec_.dagger_iteration);
  e.control_rate_hz = s.control_hz;
  e.program_version = ALVINN_VERSION;
  if (camera_) {
    const auto& c = camera_->camera();
    char cam[256];
    std::snprintf(cam, sizeof cam,
                  "{\"rows\": %d, \"cols\": %d, \"height_m\": %g, \"pitch_down_deg\": %g, "
                  "\"hfov_deg\": %g, \"forward_m\": %g, \"supersample\": %d}",
                  c.rows, c.cols, c.height_m, c.pitch_down_deg, c.hfov_deg, c.forward_m,
                  c.supersample);
    e.camera_json = cam;
  }
  return e;
}

}  // namespace alvinn::drive
