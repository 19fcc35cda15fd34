#include "drive/episodes/episode_recorder.h"

#include <algorithm>
#include <cmath>
#include <span>

#include "common/error.h"
#include "drive/drivers/recovery.h"
#include "drive/world/world.h"

namespace alvinn::drive {

// The runner's route commands are stored as the dataset's codes.
static_assert(static_cast<int>(RouteCommand::kFollowLane) == datasets::kCommandFollowLane &&
              static_cast<int>(RouteCommand::kLeft) == datasets::kCommandLeft &&
              static_cast<int>(RouteCommand::kRight) == datasets::kCommandRight &&
              static_cast<int>(RouteCommand::kStraight) == datasets::kCommandStraight &&
              static_cast<int>(RouteCommand::kChangeLeft) == datasets::kCommandChangeLeft &&
              static_cast<int>(RouteCommand::kChangeRight) == datasets::kCommandChangeRight &&
              kRouteCommandCount == datasets::kCommandCount);


EpisodeRecorder::EpisodeRecorder(RecorderOptions options) : opt_(std::move(options)) {
  ALVINN_CHECK(opt_.shift_m.size() == opt_.yaw_rad.size());
  ALVINN_CHECK(opt_.every_steps >= 1);
  episode_.bins = opt_.bins;
  output_.assign(static_cast<std::size_t>(opt_.bins.count), 0.0f);
  if (opt_.keep_traffic) episode_.traffic.offsets.push_back(0);
}

StepObserver EpisodeRecorder::observer() {
  return [this](const StepRecord& r) { record(r); };
}

void EpisodeRecorder::record(const StepRecord& r) {
  ALVINN_CHECK(r.frame != nullptr);
  const Frame& f = *r.frame;
  if (f.empty()) throw Error("recorder", "the episode has no camera: nothing to record");
  if (episode_.steps() == 0) {
    episode_.rows = f.rows;
    episode_.cols = f.cols;
    episode_.channels = f.channels;
  }
  datasets::Step s;
  s.time_s = r.time_s;
  s.expert_curvature_per_m = r.expert_curvature_per_m;
  s.expert_bin = opt_.bins.nearest_bin(static_cast<float>(r.expert_curvature_per_m));
  s.driver_curvature_per_m = r.applied_curvature_per_m;
  s.driver_is_expert = r.who == Driver::kExpert;
  s.x_m = r.ego.x;
  s.y_m = r.ego.y;
  s.heading_rad = r.ego.heading_rad;
  s.speed_mps = r.ego.speed_mps;
  s.lateral_offset_m = r.lateral_offset_m;
  s.heading_error_rad = r.heading_error_rad;
  s.intervention = r.intervention;
  s.command = r.command;
  std::span<const float> output;
  if (opt_.keep_driver_output) {
    const std::size_t n = output_.size();
    const bool has = r.activations != nullptr && r.activations->size() == n;
    if (has && !have_output_) {
      // The first step with an output: the earlier ones had none (zeros), so that the
      // episode keeps one row per step.
      episode_.driver_output.assign(episode_.steps() * n, 0.0f);
      have_output_ = true;
    }
    if (have_output_) {
      if (has) {
        std::copy(r.activations->begin(), r.activations->end(), output_.begin());
      } else {
        std::fill(output_.begin(), output_.end(), 0.0f);
      }
      output = output_;
    }
  }
  if (opt_.keep_map && episode_.steps() == 0 && r.world != nullptr) record_map(*r.world);
  episode_.append(s, f.pixels, output);
  // The infractions of each step, for the video's HUD (not for training data).
  if (opt_.keep_map) episode_.infractions.push_back(r.infractions);
  if (opt_.keep_traffic && r.world != nullptr) record_traffic(*r.world);

  if (r.who == Driver::kLearner) {
    ++learner_steps_;
    if (opt_.bins.more_than_a_bin_apart(r.driver_curvature_per_m, r.expert_curvature_per_m)) {
      ++disagreements_;
    }
  }

  if (!opt_.camera || opt_.shift_m.empty() || r.step % opt_.every_steps != 0) return;
  ALVINN_CHECK(r.world != nullptr && r.route != nullptr);
  // Follow the car along the route so that views on a looped route project onto this lap.
  const Vec2 at{r.ego.x, r.ego.y};
  hint_ = have_hint_ ? r.route->project_near(at, hint_, 200.0) : r.route->project(at);
  have_hint_ = true;
  datasets::RecoveryViews& rv = episode_.recovery;
  for (std::size_t v = 0; v < opt_.shift_m.size(); ++v) {
    const EgoPose pose = shifted_pose(r.ego, opt_.shift_m[v], opt_.yaw_rad[v]);
    opt_.camera->render(*r.world, pose, view_);
    const double label = expert_curvature_from_pose(*r.route, pose, opt_.expert, &hint_);
    rv.frames.insert(rv.frames.end(), view_.pixels.begin(), view_.pixels.end());
    rv.expert_curvature_per_m.push_back(label);
    rv.expert_bin.push_back(opt_.bins.nearest_bin(static_cast<float>(label)));
    rv.shift_m.push_back(opt_.shift_m[v]);
    rv.yaw_rad.push_back(opt_.yaw_rad[v]);
    rv.source_step.push_back(static_cast<std::int32_t>(r.step));
  }
}

void EpisodeRecorder::record_map(const World& world) {
  datasets::RoadMap& m = episode_.map;
  m = {};
  m.lane_offsets.push_back(0);
  for (const LaneGeometry& lane : world.road_network().lanes) {
    if (lane.shape.size() < 2) continue;
    for (const Vec2& p : lane.shape) {
      m.points_xy_m.push_back(p.x);
      m.points_xy_m.push_back(p.y);
    }
    m.lane_offsets.push_back(static_cast<std::int32_t>(m.points_xy_m.size() / 2));
    m.lane_widths_m.push_back(lane.width_m);
  }
  if (m.lane_widths_m.empty()) m.lane_offsets.clear();
}

void EpisodeRecorder::record_traffic(const World& world) {
  datasets::TrafficBoxes& t = episode_.traffic;
  for (const VehicleState& v : world.vehicles())
    t.boxes.insert(t.boxes.end(), {v.x, v.y, v.heading_rad, v.length_m, v.width_m});
  t.offsets.push_back(static_cast<std::int32_t>(t.boxes.size() / 5));
}

}  // namespace alvinn::drive
