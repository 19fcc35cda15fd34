#pragma once
// The environment behind alvinn.Env, inside its worker process (one SUMO per process): a
// scenario prepared once, then episodes stepped through the EpisodeRunner's step API
// (begin, then sense -> act -> advance -> judge), one request of the Python side each.

#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "datasets/video_composer.h"
#include "drive/episodes/episode_factory.h"
#include "drive/episodes/episode_runner.h"
#include "drive/world/scenario.h"
#include "render/camera.h"
#include "tools/python/wire.h"
#include "tools/scratch_dir.h"

namespace alvinn::python {

// What a reply carries: its JSON header and the raw bytes of its arrays (a frame), or a
// binary header (wire.h: "obs") with its fixed-layout payload.
struct Reply {
  nlohmann::json header = nlohmann::json::object();
  std::string payload;
  std::string binary_header;  // sent instead of header when set
};

class EnvSession {
 public:
  // Prepares the scenario ("scenario": a built-in or TOML file, or "net": a SUMO
  // .net.xml with "traffic" vehicles), the camera ("camera": null, a model file whose camera
  // to use, or an object of render::CameraConfig fields), "length_m", "length_s", "traffic"
  // and "render" (record each episode so that render() can draw the video layout).
  // Throws alvinn::Error naming the problem (every bad key at once).
  explicit EnvSession(const nlohmann::json& config);
  ~EnvSession();

  // The description of the spaces: frame shape, bins, curvature limit, scenario name.
  Reply describe() const;
  // Ends any running episode, starts one with `seed` and returns its first observation (an
  // "obs" reply, wire.h).
  Reply reset(std::uint64_t seed);
  // Applies `curvature_per_m` for one control step; an "obs" reply (wire.h): the step's
  // distance and flags, the observation after it (the last one again when the episode has
  // ended) and, at the end, the episode's metrics in its extra JSON.
  Reply step(double curvature_per_m);
  // The video layout (datasets/video_composer.h) of the last sensed step as RGB bytes.
  Reply render();

 private:
  // The "obs" reply of `record` (its step fields set by the caller): senses the new
  // observation unless the record is kEnd, then appends the frame and `extra` (when not
  // empty; an observation's fields beyond the record's go there).
  Reply observation(ObservationRecord record, nlohmann::json extra);

  std::unique_ptr<tools::ScratchDir> work_;
  drive::Scenario scenario_;
  render::CameraConfig camera_;
  bool record_ = false;
  double length_m_ = -1, length_s_ = -1;  // [m], [s]
  int traffic_ = -1;
  std::unique_ptr<drive::EpisodeSetup> setup_;
  std::unique_ptr<drive::EpisodeRunner> runner_;
  std::unique_ptr<datasets::VideoComposer> composer_;  // render(): bound to the recording
  std::size_t composed_ = 0;                           // steps composed so far
  cv::Mat bgr_;
  std::string last_frame_;                  // the last observation's pixels
  int rows_ = 0, cols_ = 0, channels_ = 0;  // its shape
  bool ended_ = true;
};

}  // namespace alvinn::python
