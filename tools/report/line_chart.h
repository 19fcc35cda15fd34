#pragma once
// Line charts for run reports (interventions/km and autonomy against DAgger iteration,
// |lateral offset| over time), drawn by gnuplot (Debian's gnuplot-nox): a PNG through its
// cairo terminal for Markdown and the README, and the same chart as SVG for the HTML report.

#include <string>
#include <utility>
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
  bool integer_x = false;   // x ticks at whole numbers only (DAgger iterations)
};

// The y range a chart shows: the data's (with 0 when spec.y_from_zero), widened by 8 % of its
// span each way (not below a 0 that bounds it), so that a flat line at the maximum (a baseline
// at 100 % autonomy) is drawn inside the frame, not on its edge.
std::pair<double, double> chart_y_range(const ChartSpec& spec,
                                        const std::vector<ChartSeries>& series);

// Draws `series` into the PNG `png_path` and the SVG `svg_path` (each written to a temporary
// name, then renamed; an empty svg_path writes the PNG only). The y range has headroom above
// and below the data, so no line runs along the frame; the legend sits below the plot, so it
// never hides data. Throws alvinn::Error naming the path when gnuplot is missing, fails, or
// a file cannot be written.
void write_line_chart(const std::string& png_path, const ChartSpec& spec,
                      const std::vector<ChartSeries>& series, const std::string& svg_path = "");

}  // namespace alvinn::tools
