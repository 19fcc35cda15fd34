#include "render/image_io.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/text_file.h"

namespace alvinn::render {

void write_png(const std::string& path, int rows, int cols, int channels,
               std::span<const std::uint8_t> pixels, int scale) {
  if (rows < 1 || cols < 1 || (channels != 1 && channels != 3) || scale < 1 ||
      pixels.size() != static_cast<std::size_t>(rows) * cols * channels) {
    throw Error(path, "image of " + std::to_string(rows) + "x" + std::to_string(cols) + "x" +
                          std::to_string(channels) + " with " + std::to_string(pixels.size()) +
                          " bytes at scale " + std::to_string(scale) + " cannot be written");
  }
  const cv::Mat src(rows, cols, channels == 1 ? CV_8UC1 : CV_8UC3,
                    const_cast<std::uint8_t*>(pixels.data()));
  cv::Mat bgr, big;
  if (channels == 3) {
    cv::cvtColor(src, bgr, cv::COLOR_RGB2BGR);
  } else {
    bgr = src;
  }
  cv::resize(bgr, big, cv::Size(cols * scale, rows * scale), 0, 0, cv::INTER_NEAREST);
  // Through the one temporary naming (common/text_file.h; the extension stays .png, which
  // is what OpenCV picks the format by): never half a PNG under the final name.
  write_via_temporary(path, [&](const std::filesystem::path& tmp) {
    bool ok = false;
    try {
      ok = cv::imwrite(tmp.string(), big);
    } catch (const cv::Exception& e) {
      throw Error(path, std::string("cannot write PNG: ") + e.what());
    }
    if (!ok) throw Error(path, "cannot write PNG (does the folder exist?)");
  });
}

}  // namespace alvinn::render
