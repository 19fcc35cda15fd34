#pragma once
// The one factory of an episode: from a converted scenario and a spec to the camera, the
// driver (the expert, a network, or DAgger's beta-mixture of both), the recorder, the hooks
// and the runner's options. The command line (drive, collect, render), DAgger's rollouts and
// evaluations and the benchmark suites all build their episodes here, inside the worker
// process that runs them (it makes an OSMesa context).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "datasets/episode.h"
#include "drive/camera/camera_source.h"
#include "drive/drivers/policy.h"
#include "drive/drivers/recovery.h"
#include "drive/episodes/episode_runner.h"
#include "render/appearance.h"
#include "render/camera.h"

namespace alvinn::drive {

// Who drives an episode.
struct DriverChoice {
  std::string model_file;  // "" = the expert alone
  // With a model: the probability that the expert drives a step (DAgger's beta); 0 = the
  // network alone, 1 = the expert alone (its recording still uses the network's bins).
  double beta = 0;
};

// Everything that makes one episode.
struct EpisodeSpec {
  const Scenario* scenario = nullptr;  // converted (prepare_scenario); required
  std::uint64_t seed = 1;              // SUMO, traffic, the mixture, noise, the policy's reset
  DriverChoice driver;
  // The camera: by default the model's (camera_for_model) when a network drives or the
  // episode is recorded, else none (the expert needs no frames). Set it to render anyway.
  std::optional<render::CameraConfig> camera;
  render::Appearance appearance;  // the camera's look (suites randomise it per episode)
  double length_m = -1;           // [m] overrides the scenario's episode length when >= 0
  double length_s = -1;           // [s] likewise
  int traffic = -1;               // overrides the scenario's traffic when >= 0
  double noise_std_per_m = 0;     // [1/m] Ornstein-Uhlenbeck steering noise (0 = none)
  double noise_tau_s = 1.0;       // [s] its correlation time
  bool keep_trajectory = false;   // EpisodeResult::trajectory
  bool record = false;            // keep the episode (frames, labels, map, traffic, outputs)
  const RecoveryConfig* recovery = nullptr;  // with record: render recovery views too
  int dagger_iteration = 0;                  // written into the recording
  // With record: the bins the labels are recorded with when no network drives (a network's
  // own bins win); unset = BinLayout{}.
  std::optional<BinLayout> label_bins;
  double stuck_s = -1;  // [s] overrides the scenario's episode.stuck_s when >= 0 (0 = never)
  StepObserver observer;  // optional, called after the recorder each step (fault injection)
};

// One episode built from a spec, ready to run (or to step with an EpisodeRunner over
// options()). Owns the camera, the policies, the recorder and the hooks. Not copyable.
// Who drives, in words (the video's HUD): "expert"; "model NAME.alv"; or, for DAgger's data
// (an iteration above 0, or a beta strictly between 0 and 1), "DAgger it N  beta B  model
// NAME.alv" (NAME: the model file's name without its folder).
std::string driver_label(const DriverChoice& driver, int dagger_iteration);

class EpisodeSetup {
 public:
  // Loads the model (alvinn::Error naming the file when it is missing or bad), makes the
  // camera (alvinn::Error when no GL context can be made), the driver and the recorder.
  explicit EpisodeSetup(EpisodeSpec spec);
  ~EpisodeSetup();
  EpisodeSetup(const EpisodeSetup&) = delete;
  EpisodeSetup& operator=(const EpisodeSetup&) = delete;

  // Runs the whole episode with the chosen driver (run_episode). Once per setup.
  EpisodeResult run();
  // The runner's options (camera, observer, hooks, lengths) of this episode.
  const EpisodeOptions& options() const { return options_; }
  // The driver of the spec.
  Policy& policy() { return *driver_; }
  // The camera, or null when the episode renders no frames.
  CameraSource* camera() { return camera_.get(); }
  // The recording (spec.record only) with its attributes filled: scenario, seed, DAgger
  // iteration, beta, who drove (driver_label), control rate, program version and camera.
  datasets::Episode& recording();

 private:
  struct Parts;
  EpisodeSpec spec_;
  std::unique_ptr<CameraSource> camera_;
  std::unique_ptr<Parts> parts_;
  Policy* driver_ = nullptr;
  EpisodeOptions options_;
};

}  // namespace alvinn::drive
