#pragma once
// A small line chart written as PNG with OpenCV's drawing primitives, for run reports
// (interventions/km and autonomy against DAgger iteration, |lateral offset| over time).
// Self-contained: no fonts or plotting libraries beyond OpenCV's Hershey fonts.

#include <string>
#include <vector>

namespace alvinn::tools {

// One named series of (x, y) points; `dashed` draws it as a dashed line (baselines).
struct ChartSeries {
  std::string label;
  std::vector<double> x, y;
  unsigned rgb = 0x1f77b4;  // 0xRRGGBB
  bool dashed = false;
  bool markers = true;
};

struct ChartSpec {
  std::string title, x_label, y_label;
  int width_px = 800, height_px = 450;
  bool y_from_zero = true;  // include 0 in the y range
};

// Draws `series` into a PNG at `path` (written to a temporary name, then renamed).
// Throws alvinn::Error naming the path if it cannot be written.
void write_line_chart(const std::string& path, const ChartSpec& spec,
                      const std::vector<ChartSeries>& series);

}  // namespace alvinn::tools
