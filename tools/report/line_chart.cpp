#include "tools/report/line_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <system_error>

#include "common/error.h"
#include "common/file_lock.h"
#include "common/number_text.h"
#include "common/text_file.h"
#include "drive/world/subprocess.h"

namespace alvinn::tools {
namespace {

namespace fs = std::filesystem;

// A gnuplot string literal: double quotes, with backslash and quote escaped (enhanced text
// is off, so no other character is special).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n' || c == '\r') c = ' ';
    out += c;
  }
  return out + "\"";
}

std::string colour(unsigned rgb) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "#%06x", rgb & 0xffffff);
  return buf;
}

// The smallest and largest x and y over the finite points of all series ({0, 1, 0, 1} when
// there are none).
struct Bounds {
  double x0, x1, y0, y1;
};
Bounds data_bounds(const std::vector<ChartSeries>& series) {
  const double inf = std::numeric_limits<double>::infinity();
  Bounds b{inf, -inf, inf, -inf};
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        b.x0 = std::min(b.x0, s.x[i]);
        b.x1 = std::max(b.x1, s.x[i]);
        b.y0 = std::min(b.y0, s.y[i]);
        b.y1 = std::max(b.y1, s.y[i]);
      }
  return std::isfinite(b.x0) ? b : Bounds{0, 1, 0, 1};
}

}  // namespace

std::pair<double, double> chart_y_range(const ChartSpec& spec,
                                        const std::vector<ChartSeries>& series) {
  const Bounds b = data_bounds(series);
  double y0 = b.y0, y1 = b.y1;
  if (spec.y_from_zero) y0 = std::min(y0, 0.0), y1 = std::max(y1, 0.0);
  if (y1 - y0 < 1e-9) y0 -= 0.5, y1 += 0.5;
  const double pad = 0.08 * (y1 - y0);
  return {spec.y_from_zero && y0 == 0 ? 0.0 : y0 - pad, y1 + pad};
}

namespace {

// The series as gnuplot data blocks, one per series (index i), non-finite points left out.
std::string data_text(const std::vector<ChartSeries>& series) {
  std::string text;
  for (const auto& s : series) {
    bool any = false;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        text += shortest_text(s.x[i]) + " " + shortest_text(s.y[i]) + "\n";
        any = true;
      }
    if (!any) text += "NaN NaN\n";  // an empty block would shift the indices of the rest
    text += "\n\n";
  }
  return text;
}

std::string script_text(const ChartSpec& spec, const std::vector<ChartSeries>& series,
                        const fs::path& data, const fs::path& png, const fs::path& svg) {
  const auto [y0, y1] = chart_y_range(spec, series);
  // x: the data's range exactly (time axes), or a quarter step beyond the first and last
  // iteration so that their markers are not on the frame.
  const Bounds b = data_bounds(series);
  double x_lo = b.x0, x_hi = b.x1;
  if (spec.integer_x) x_lo -= 0.25, x_hi += 0.25;
  if (x_hi - x_lo < 1e-9) x_lo -= 0.5, x_hi += 0.5;
  std::ostringstream g;
  g << "set encoding utf8\n"
    << "set title " << quoted(spec.title) << "\n"
    << "set xlabel " << quoted(spec.x_label) << "\n"
    << "set ylabel " << quoted(spec.y_label) << "\n"
    << "set grid ytics lc rgb '#dddddd' lw 1 dt 1\n"
    << "set border 3\nset tics nomirror\n"
    << "set key outside below center horizontal noautotitle\n"
    << "set yrange [" << shortest_text(y0) << ":" << shortest_text(y1) << "]\n"
    << "set xrange [" << shortest_text(x_lo) << ":" << shortest_text(x_hi) << "]\n";
  if (spec.integer_x) g << "set xtics 1 format '%.0f'\nset mxtics 1\n";
  g << "plot ";
  for (size_t i = 0; i < series.size(); ++i) {
    const ChartSeries& s = series[i];
    g << (i ? ", \\\n  " : "") << quoted(data.string()) << " index " << i << " using 1:2 with "
      << (s.markers ? "linespoints pt 7 ps 0.8" : "lines") << " lw 2 dt " << (s.dashed ? 2 : 1)
      << " lc rgb '" << colour(s.rgb) << "' title " << quoted(s.label);
  }
  if (series.empty()) g << "NaN notitle";
  g << "\n";
  const std::string plot = g.str();
  std::ostringstream out;
  out << "set terminal pngcairo size " << spec.width_px << "," << spec.height_px
      << " noenhanced font 'DejaVu Sans,10' background '#ffffff'\n"
      << "set output " << quoted(png.string()) << "\n"
      << plot;
  if (!svg.empty())
    out << "set terminal svg size " << spec.width_px << "," << spec.height_px
        << " noenhanced font 'DejaVu Sans,11' background '#ffffff'\n"
        << "set output " << quoted(svg.string()) << "\nreplot\n";
  out << "unset output\n";
  return out.str();
}

}  // namespace

void write_line_chart(const std::string& png_path, const ChartSpec& spec,
                      const std::vector<ChartSeries>& series, const std::string& svg_path) {
  // Script, data and log as temporaries beside the chart: a killed run leaves only names the
  // next writer of the folder removes (common/text_file.h).
  const fs::path base = fs::path(png_path).replace_extension(".gnuplot");
  const fs::path script = temporary_path(base), data = temporary_path(fs::path(base) += ".dat");
  const fs::path log = temporary_path(fs::path(base) += ".log");
  const FileLock own_script = own_temporary(script, png_path);
  const FileLock own_data = own_temporary(data, png_path);
  const FileLock own_log = own_temporary(log, png_path);
  struct Cleanup {
    std::vector<fs::path> files;
    ~Cleanup() {
      std::error_code ignored;
      for (const auto& f : files) fs::remove(f, ignored);
    }
  } cleanup{{script, data, log}};
  write_file_atomically(data, data_text(series));
  auto draw = [&](const fs::path& png_tmp, const fs::path& svg_tmp) {
    write_file_atomically(script, script_text(spec, series, data, png_tmp, svg_tmp));
    const int status = drive::run_command({"gnuplot", script.string()}, log.string());
    if (status == 127)
      throw Error(png_path,
                  "cannot run gnuplot (install Debian's gnuplot-nox: tools/install-deps.sh)");
    if (status != 0)
      throw Error(png_path, "gnuplot failed (exit status " + std::to_string(status) +
                                "): " + drive::tail_of_file(log.string(), 5));
    std::error_code ec;
    if (!fs::exists(png_tmp, ec) || fs::file_size(png_tmp, ec) == 0)
      throw Error(png_path, "gnuplot wrote no PNG: " + drive::tail_of_file(log.string(), 5));
  };
  write_via_temporary(png_path, [&](const fs::path& png_tmp) {
    if (svg_path.empty()) return draw(png_tmp, {});
    write_via_temporary(svg_path, [&](const fs::path& svg_tmp) { draw(png_tmp, svg_tmp); });
  });
}

}  // namespace alvinn::tools
