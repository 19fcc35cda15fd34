#include "datasets/video_export.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "common/error.h"
#include "common/output_files.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "datasets/compose_ahead.h"
#include "datasets/h264_writer.h"

namespace alvinn::datasets {

namespace fs = std::filesystem;

namespace {

void require_writable_folder(const fs::path& out) {
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(out.string(), "output folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error(out.string(), "output folder " + dir.string() + " is not writable");
}

// Writes `out` through its temporary (common/text_file.h; the name keeps the extension,
// which selects the container and codec), OpenCV's exceptions said in our words.
template <class F>
void write_via_temporary(const fs::path& out, F&& write) {
  alvinn::write_via_temporary(out, [&](const fs::path& tmp) {
    try {
      write(tmp);
    } catch (const cv::Exception& e) {
      throw Error(out.string(), std::string("OpenCV: ") + e.what());
    }
  });
}

}  // namespace

FrameSource::FrameSource(const Episode& a, const VideoOptions& o, const Episode* b)
    : a_(a), b_(b), options_(o), ca_(a, o.layout) {
  size_ = ca_.size();
  last_ = a.steps();
  if (b) {
    if (b->scenario != a.scenario || b->seed != a.seed)
      throw Error("video: side by side needs the same scenario and seed (" + a.scenario + "/" +
                  std::to_string(a.seed) + " vs " + b->scenario + "/" + std::to_string(b->seed) +
                  ")");
    if (b->rows != a.rows || b->cols != a.cols)
      throw Error("video: side by side needs the same frame geometry");
    cb_ = std::make_unique<VideoComposer>(*b, o.layout);
    size_.width += cb_->size().width;
    last_ = std::min(last_, b->steps());
  }
  first_ = o.from;
  last_ = std::min(last_, o.to);
  if (first_ >= last_)
    throw Error("video: empty frame range [" + std::to_string(o.from) + ", " +
                (o.to == SIZE_MAX ? std::string("end") : std::to_string(o.to)) +
                ") of an episode of " + std::to_string(last_) + " steps");
  if (o.saliency) heat_.resize(size_t(a.rows) * a.cols);
}

void FrameSource::compose(size_t step, cv::Mat& out) {
  out.create(size_, CV_8UC3);
  cv::Mat left = out(cv::Rect(0, 0, ca_.size().width, ca_.size().height));
  const float* heat = nullptr;
  if (options_.saliency && options_.saliency(a_, step, heat_)) heat = heat_.data();
  ca_.compose(step, left, heat);
  if (cb_) {
    cv::Mat right = out(cv::Rect(ca_.size().width, 0, cb_->size().width, cb_->size().height));
    heat = nullptr;
    if (options_.saliency && options_.saliency(*b_, step, heat_)) heat = heat_.data();
    cb_->compose(step, right, heat);
  }
}

VideoStats export_video(const Episode& episode, const fs::path& out, const VideoOptions& o,
                        const Episode* compare) {
  if (!(o.speed > 0) || !std::isfinite(o.speed))
    throw Error(out.string(), "speed must be a positive number");
  if (o.fourcc.size() != 4) throw Error(out.string(), "fourcc must have 4 characters");
  require_writable_folder(out);
  FrameSource source(episode, o, compare);
  VideoStats stats;
  stats.size = source.size();
  stats.fps = episode.control_rate_hz * o.speed;
  write_via_temporary(out, [&](const fs::path& tmp) {
    // Frames come from a second thread (composing overlaps encoding) or from this one.
    std::unique_ptr<ComposeAhead> ahead;
    if (o.compose_ahead) ahead = std::make_unique<ComposeAhead>(source);
    size_t next = source.first();
    cv::Mat own;
    auto next_frame = [&]() -> const cv::Mat* {
      if (ahead) return ahead->next();
      if (next == source.last()) return nullptr;
      source.compose(next++, own);
      return &own;
    };
    if (o.fourcc == "avc1") {
      try {
        H264Writer writer(tmp, stats.size, stats.fps, {o.preset});
        while (const cv::Mat* f = next_frame()) {
          writer.write(*f);
          ++stats.frames;
        }
        writer.close();
      } catch (const Error& e) {
        throw Error(out.string(), e.what());  // name the file asked for, not the temporary
      }
    } else {
      cv::VideoWriter writer;
      const int fourcc =
          cv::VideoWriter::fourcc(o.fourcc[0], o.fourcc[1], o.fourcc[2], o.fourcc[3]);
      if (!writer.open(tmp.string(), cv::CAP_FFMPEG, fourcc, stats.fps, stats.size, true))
        throw Error(out.string(), "cannot open a '" + o.fourcc + "' video writer (FFmpeg)");
      while (const cv::Mat* f = next_frame()) {
        writer.write(*f);
        ++stats.frames;
      }
      writer.release();
    }
    std::error_code ec;
    if (fs::file_size(tmp, ec) == 0 || ec) throw Error(out.string(), "the encoder wrote no data");
  });
  return stats;
}

namespace {

fs::path frame_path(const fs::path& dir, size_t step) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06zu.png", step);
  return dir / name;
}

}  // namespace

void claim_png_sequence(const FrameSource& source, const fs::path& dir) {
  make_writable_folder(dir);
  // A frame of ours, or nothing, is replaced; every refusal said at once.
  Problems refused;
  for (size_t i = source.first(); i < source.last(); ++i) {
    try {
      claim_output_file(frame_path(dir, i), kPngFileKind);
    } catch (const Error& e) {
      refused.add(e.what());
    }
  }
  refused.throw_if_any(dir.string());
}

size_t export_png_sequence(const Episode& episode, const fs::path& dir, const VideoOptions& o,
                           const Episode* compare) {
  FrameSource source(episode, o, compare);
  claim_png_sequence(source, dir);  // all of them before the first is written
  cv::Mat frame;
  size_t n = 0;
  for (size_t i = source.first(); i < source.last(); ++i) {
    source.compose(i, frame);
    const fs::path out = frame_path(dir, i);
    write_via_temporary(out, [&](const fs::path& tmp) {
      if (!cv::imwrite(tmp.string(), frame)) throw Error(out.string(), "cannot write the PNG");
    });
    ++n;
  }
  return n;
}

cv::Size export_contact_sheet(const Episode& episode, const fs::path& out, const VideoOptions& o,
                              size_t every, int columns, double tile_scale) {
  if (every == 0) throw Error(out.string(), "contact sheet: --every must be at least 1");
  if (columns < 1) throw Error(out.string(), "contact sheet: columns must be at least 1");
  if (!(tile_scale > 0 && tile_scale <= 4))
    throw Error(out.string(), "contact sheet: tile scale must lie in (0, 4]");
  require_writable_folder(out);
  FrameSource source(episode, o, nullptr);
  const size_t tiles = (source.last() - source.first() + every - 1) / every;
  const cv::Size tile(std::max(1, int(std::lround(source.size().width * tile_scale))),
                      std::max(1, int(std::lround(source.size().height * tile_scale))));
  const int cols = int(std::min<size_t>(size_t(columns), tiles));
  const int rows = int((tiles + size_t(cols) - 1) / size_t(cols));
  cv::Mat sheet(rows * tile.height, cols * tile.width, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat frame;
  size_t k = 0;
  for (size_t i = source.first(); i < source.last(); i += every, ++k) {
    source.compose(i, frame);
    cv::Mat cell = sheet(cv::Rect(int(k % size_t(cols)) * tile.width,
                                  int(k / size_t(cols)) * tile.height, tile.width, tile.height));
    cv::resize(frame, cell, tile, 0, 0, tile_scale < 1 ? cv::INTER_AREA : cv::INTER_NEAREST);
  }
  write_via_temporary(out, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), sheet)) throw Error(out.string(), "cannot write the PNG");
  });
  return sheet.size();
}

}  // namespace alvinn::datasets
