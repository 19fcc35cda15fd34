#pragma once
// What a Policy sees at one control step, and the hook through which a camera produces it.

#include <cstdint>
#include <vector>

#include "drive/world/world_types.h"

namespace alvinn::drive {

// A camera frame: rows × cols × channels uint8, row 0 at the top, channels interleaved.
// Default: 30 rows × 32 columns × 1 channel (ALVINN's retina).
struct Frame {
  int rows = 0, cols = 0, channels = 0;
  std::vector<std::uint8_t> pixels;  // rows*cols*channels
  bool empty() const { return pixels.empty(); }
};

// Observation handed to a Policy. `frame` is empty when the run has no camera.
struct Observation {
  Frame frame;
  double time_s = 0;     // [s] since the episode started
  double speed_mps = 0;  // [m/s] the ego's own speed (a speedometer is fair to read)
  // The route command a navigator gives at this step (drive/world/route_commands.h codes:
  // 0 follow-lane, 1 left, 2 right, 3 straight), fair to read as a driver hears it; 0 when
  // the episode has no route commands.
  std::uint8_t command = 0;
};

class World;

// Produces the ego camera frame for the current world state. Implemented in drive/ by
// the camera that converts the World into a render::Scene. Not thread-safe: one per
// worker process.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Renders what a camera mounted on a car at `ego` sees in `world` right now into `out`
  // (reusing its buffer). Any pose works, so recovery views (shifted, rotated cameras)
  // use the same call. Throws alvinn::Error if rendering is impossible.
  virtual void render(const World& world, const EgoPose& ego, Frame& out) = 0;
};

}  // namespace alvinn::drive
