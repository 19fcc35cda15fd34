#pragma once
// Camera configuration and pose: where the ego camera sits on the car, what it sees, and
// the format of the frames it produces (ALVINN's 30x32 retina by default).

#include <string>
#include <vector>

namespace alvinn::render {

// Pixel format of a camera frame. Channels are interleaved, rows top-down.
enum class ColourMode {
  kGray,  // 1 channel, luma (BT.601) of the rendered RGB — the default
  kRgb,   // 3 channels R, G, B
  kBlue,  // 1 channel, the blue channel alone (ALVINN's camera input)
};

// Number of channels a frame of `mode` has (1 or 3).
int channels(ColourMode mode);

// Parses "gray", "rgb" or "blue"; throws alvinn::Error naming `where` otherwise.
ColourMode parse_colour_mode(const std::string& text, const std::string& where);

// The ego camera: mounting on the car, optics and output format. Defaults modelled on
// ALVINN and CARLA's CoRL-2017 camera: 1.5 m up, tilted 12 degrees down.
struct CameraConfig {
  double height_m = 1.5;         // lens above the ground [m]
  double pitch_down_deg = 12.0;  // tilt below the horizon [deg]
  double hfov_deg = 60.0;        // horizontal field of view [deg]
  double forward_m = 1.2;        // mounting point ahead of the car's reference point [m]
  double left_m = 0.0;           // mounting point to the left of the reference point [m]
  int rows = 30;                 // output rows (ALVINN: 30)
  int cols = 32;                 // output columns (ALVINN: 32)
  int supersample = 3;           // rendered at rows*s x cols*s, area-averaged down
  ColourMode colour = ColourMode::kGray;
  double near_m = 0.3;       // near clip plane [m]
  double far_m = 1500;       // far clip plane [m] (the grass reaches the horizon)
  double road_draw_m = 250;  // road geometry farther away than this is skipped [m]
};

// Every problem of `config`, one sentence each; empty when valid.
std::vector<std::string> problems(const CameraConfig& config);

// Throws alvinn::Error naming `where` and listing every problem, if any.
void validate(const CameraConfig& config, const std::string& where);

// A camera's pose in the world: lens position and viewing direction.
struct CameraPose {
  double x = 0, y = 0, z = 1.5;  // lens position [m]
  double heading_rad = 0;        // viewing direction, counter-clockwise from +x [rad]
  double pitch_down_rad = 0;     // tilt below the horizon [rad]
};

// The lens pose of `config` mounted on a car whose reference point is at (x, y) [m] with
// heading [rad]; height_offset_m and pitch_offset_rad add appearance jitter.
CameraPose mount(const CameraConfig& config, double x, double y, double heading_rad,
                 double height_offset_m = 0, double pitch_offset_rad = 0);

}  // namespace alvinn::render
