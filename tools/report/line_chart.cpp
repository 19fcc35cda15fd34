#include "tools/report/line_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/text_file.h"

namespace alvinn::tools {
namespace {

cv::Scalar bgr(unsigned rgb) {
  return cv::Scalar(rgb & 0xff, (rgb >> 8) & 0xff, (rgb >> 16) & 0xff);
}

// A "nice" tick step (1, 2 or 5 × 10^k) giving about `target` ticks over `span`.
double tick_step(double span, int target) {
  const double raw = span / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= f * mag) return f * mag;
  }
  return 10.0 * mag;
}

std::string format_tick(double v, double step) {
  char buf[32];
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

void dashed_line(cv::Mat& img, cv::Point2d a, cv::Point2d b, const cv::Scalar& colour) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const double dash = 8.0;
  for (double s = 0; s < len; s += 2 * dash) {
    const double e = std::min(s + dash, len);
    cv::line(img, a + (b - a) * (s / len), a + (b - a) * (e / len), colour, 2, cv::LINE_AA);
  }
}

}  // namespace

void write_line_chart(const std::string& path, const ChartSpec& spec,
                      const std::vector<ChartSeries>& series) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series) {
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  if (!std::isfinite(x0)) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  if (spec.y_from_zero) { y0 = std::min(y0, 0.0); y1 = std::max(y1, 0.0); }
  if (x1 - x0 < 1e-12) { x0 -= 0.5; x1 += 0.5; }
  if (y1 - y0 < 1e-12) { y0 -= 0.5; y1 += 0.5; }
  const double ystep = tick_step(y1 - y0, 5);
  y0 = std::floor(y0 / ystep) * ystep;
  y1 = std::ceil(y1 / ystep) * ystep;
  const double xstep = tick_step(x1 - x0, 8);

  cv::Mat img(spec.height_px, spec.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 58, bottom = 60;
  const cv::Rect plot(left, top, spec.width_px - left - right, spec.height_px - top - bottom);
  auto px = [&](double x, double y) {
    return cv::Point2d(plot.x + (x - x0) / (x1 - x0) * plot.width,
                       plot.y + plot.height - (y - y0) / (y1 - y0) * plot.height);
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (double y = y0; y <= y1 + 1e-9; y += ystep) {
    cv::line(img, px(x0, y), px(x1, y), grey, 1);
    cv::putText(img, format_tick(y, ystep), px(x0, y) + cv::Point2d(-60, 5), font, 0.4, black);
  }
  for (double x = std::ceil(x0 / xstep) * xstep; x <= x1 + 1e-9; x += xstep) {
    cv::line(img, px(x, y0), px(x, y0) + cv::Point2d(0, 5), black, 1);
    cv::putText(img, format_tick(x, xstep), px(x, y0) + cv::Point2d(-8, 20), font, 0.4, black);
  }
  cv::rectangle(img, plot, black, 1);
  cv::putText(img, spec.title, {left, 24}, font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, spec.x_label, {left + plot.width / 2 - 40, spec.height_px - 15}, font, 0.45,
              black, 1, cv::LINE_AA);
  cv::putText(img, spec.y_label, {5, top - 8}, font, 0.45, black, 1, cv::LINE_AA);

  for (const auto& s : series) {
    const cv::Scalar c = bgr(s.rgb);
    for (size_t i = 1; i < s.x.size() && i < s.y.size(); ++i) {
      if (s.dashed) dashed_line(img, px(s.x[i - 1], s.y[i - 1]), px(s.x[i], s.y[i]), c);
      else cv::line(img, px(s.x[i - 1], s.y[i - 1]), px(s.x[i], s.y[i]), c, 2, cv::LINE_AA);
    }
    if (s.markers) {
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        cv::circle(img, px(s.x[i], s.y[i]), 4, c, cv::FILLED, cv::LINE_AA);
    }
  }

  // Legend last, in a white box at the top right, so no data line crosses its text.
  const int legend_w = 250, legend_h = 18 * static_cast<int>(series.size()) + 8;
  const cv::Rect legend_box(plot.x + plot.width - legend_w - 6, plot.y + 6, legend_w, legend_h);
  cv::rectangle(img, legend_box, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(img, legend_box, grey, 1);
  int legend_y = legend_box.y + 14;
  for (const auto& s : series) {
    const cv::Scalar c = bgr(s.rgb);
    const cv::Point2d l(legend_box.x + 8, legend_y);
    if (s.dashed) dashed_line(img, l, l + cv::Point2d(30, 0), c);
    else cv::line(img, l, l + cv::Point2d(30, 0), c, 2, cv::LINE_AA);
    cv::putText(img, s.label, l + cv::Point2d(38, 5), font, 0.42, black, 1, cv::LINE_AA);
    legend_y += 18;
  }

  write_via_temporary(path, [&](const std::filesystem::path& tmp) {
    bool ok = false;
    try {
      ok = cv::imwrite(tmp.string(), img);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw Error(path, "cannot write the chart PNG");
  });
}

}  // namespace alvinn::tools
