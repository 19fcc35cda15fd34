#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/error.h"
#include "datasets/video_export.h"
#include "tests/datasets/test_util.h"

namespace alvinn::datasets {
namespace {

namespace fs = std::filesystem;
using testing::make_episode;
using testing::TempDir;

// Codec tolerances for a read-back H.264 frame against the composed one.
constexpr double kMinPsnrDb = 30.0;
constexpr double kMaxMeanAbsDiff = 4.0;

std::string run(const std::string& cmd) {
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (pipe && std::fgets(buf, sizeof buf, pipe)) out += buf;
  if (pipe) ::pclose(pipe);
  return out;
}

nlohmann::json ffprobe_stream(const fs::path& p) {
  const std::string out =
      run("ffprobe -v error -count_frames -show_streams -of json '" + p.string() + "'");
  const auto j = nlohmann::json::parse(out);
  return j.at("streams").at(0);
}

// make_episode with its labels clamped into the bins, whatever the default layout's range.
Episode clamped_episode(size_t steps, uint64_t seed = 3) {
  Episode e = make_episode(steps, seed);
  for (auto& b : e.expert_bin) b = std::clamp(b, 0, e.bins.count - 1);
  return e;
}

bool no_files_named_like(const fs::path& dir, const std::string& stem) {
  for (const auto& f : fs::directory_iterator(dir))
    if (f.path().filename().string().rfind(stem, 0) == 0) return false;
  return true;
}

TEST(VideoExport, WritesH264WithOneFramePerStep) {
  TempDir dir;
  const Episode e = clamped_episode(60);
  const fs::path out = dir.path() / "e.mp4";
  const VideoStats st = export_video(e, out, {});
  EXPECT_EQ(st.frames, 60u);
  EXPECT_EQ(st.fps, 10.0);
  const auto s = ffprobe_stream(out);
  EXPECT_EQ(s.at("codec_name"), "h264");
  EXPECT_EQ(s.at("nb_read_frames"), "60");
  EXPECT_EQ(s.at("width").get<int>(), st.size.width);
  EXPECT_EQ(s.at("height").get<int>(), st.size.height);
  EXPECT_EQ(s.at("r_frame_rate"), "10/1");
  cv::VideoCapture cap(out.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  int n = 0;
  cv::Mat f;
  while (cap.read(f)) ++n;
  EXPECT_EQ(n, 60);
  EXPECT_TRUE(no_files_named_like(dir.path(), "e.tmp-"));
}

TEST(VideoExport, FrameReadBackMatchesComposedFrame) {
  TempDir dir;
  const Episode e = clamped_episode(40);
  const fs::path out = dir.path() / "e.mp4";
  export_video(e, out, {});
  VideoComposer composer(e, VideoLayout{});
  cv::VideoCapture cap(out.string(), cv::CAP_FFMPEG);
  cv::Mat got, want;
  for (size_t i = 0; i <= 25; ++i) ASSERT_TRUE(cap.read(got));
  for (size_t i = 0; i <= 25; ++i) composer.compose(i, want);
  ASSERT_EQ(got.size(), want.size());
  cv::Mat diff;
  cv::absdiff(got, want, diff);
  const cv::Scalar mean = cv::mean(diff);
  const double mad = (mean[0] + mean[1] + mean[2]) / 3;
  const double psnr = cv::PSNR(got, want);
  EXPECT_LT(mad, kMaxMeanAbsDiff);
  EXPECT_GT(psnr, kMinPsnrDb);
  // And a different step does not match as well: the check can fail.
  composer.compose(5, want);
  EXPECT_LT(cv::PSNR(got, want), psnr - 3);
}

TEST(VideoExport, RangeSpeedAndPanels) {
  TempDir dir;
  const Episode e = clamped_episode(50);
  VideoOptions o;
  o.from = 10;
  o.to = 25;
  o.speed = 2.0;
  o.layout.show_map = false;
  o.layout.show_bins = false;
  o.layout.show_hud = false;
  const fs::path out = dir.path() / "part.mp4";
  const VideoStats st = export_video(e, out, o);
  EXPECT_EQ(st.frames, 15u);
  EXPECT_EQ(st.size, cv::Size(32 * 8, 30 * 8));
  const auto s = ffprobe_stream(out);
  EXPECT_EQ(s.at("nb_read_frames"), "15");
  EXPECT_EQ(s.at("r_frame_rate"), "20/1");
  // The camera view alone is the frame enlarged with nearest neighbour.
  cv::Mat want;
  VideoComposer(e, o.layout).compose(10, want);
  const cv::Vec3b px = want.at<cv::Vec3b>(5 * 8 + 3, 7 * 8 + 4);
  EXPECT_EQ(px[0], e.frame(10)[5 * 32 + 7]);
}

TEST(VideoExport, SideBySideNeedsSameScenarioAndSeed) {
  TempDir dir;
  const Episode a = clamped_episode(30, 5);
  Episode b = clamped_episode(20, 5);
  b.dagger_iteration = 4;
  const VideoStats st = export_video(a, dir.path() / "ab.mp4", {}, &b);
  EXPECT_EQ(st.frames, 20u);
  EXPECT_EQ(st.size.width, 2 * VideoComposer(a, {}).size().width);
  EXPECT_EQ(ffprobe_stream(dir.path() / "ab.mp4").at("nb_read_frames"), "20");
  const Episode c = clamped_episode(30, 6);
  EXPECT_THROW(export_video(a, dir.path() / "ac.mp4", {}, &c), Error);
  EXPECT_FALSE(fs::exists(dir.path() / "ac.mp4"));
}

TEST(VideoExport, BadOutputOrOptionsFailCleanly) {
  TempDir dir;
  const Episode e = clamped_episode(10);
  auto message = [&](const fs::path& out, const VideoOptions& o) {
    try {
      export_video(e, out, o);
    } catch (const Error& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  const fs::path missing = dir.path() / "no" / "such" / "e.mp4";
  EXPECT_NE(message(missing, {}).find(missing.string() + ": output folder"), std::string::npos);
  std::ofstream(dir.path() / "file") << "x";
  EXPECT_NE(message(dir.path() / "file" / "e.mp4", {}), "");
  VideoOptions range;
  range.from = 10;
  EXPECT_NE(message(dir.path() / "r.mp4", range).find("empty frame range"), std::string::npos);
  VideoOptions speed;
  speed.speed = 0;
  EXPECT_NE(message(dir.path() / "s.mp4", speed).find("speed"), std::string::npos);
  VideoOptions scale;
  scale.layout.scale = 0;
  EXPECT_NE(message(dir.path() / "c.mp4", scale).find("scale"), std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir.path()) ||
              (std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator{}) == 1));
}

TEST(VideoExport, FailureMidwayLeavesNoPartialVideo) {
  TempDir dir;
  const Episode e = clamped_episode(30);
  VideoOptions o;
  o.saliency = [](const Episode&, size_t step, std::vector<float>&) -> bool {
    if (step == 17) throw Error("saliency: model failed");
    return false;
  };
  const fs::path out = dir.path() / "e.mp4";
  EXPECT_THROW(export_video(e, out, o), Error);
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(VideoExport, SaliencyIsBlendedOverTheView) {
  const Episode e = clamped_episode(5);
  VideoOptions o;
  o.saliency = [](const Episode& ep, size_t, std::vector<float>& heat) {
    std::fill(heat.begin(), heat.end(), 0.0f);
    heat[size_t(ep.cols) * 10 + 10] = 1.0f;
    return true;
  };
  FrameSource with(e, o), without(e, {});
  cv::Mat a, b;
  with.compose(2, a);
  without.compose(2, b);
  const cv::Point hot(10 * 8 + 4, 36 + 10 * 8 + 4), cold(20 * 8 + 4, 36 + 20 * 8 + 4);
  EXPECT_NE(a.at<cv::Vec3b>(hot), b.at<cv::Vec3b>(hot));
  EXPECT_NE(a.at<cv::Vec3b>(cold), b.at<cv::Vec3b>(cold));  // JET's blue at 0 tints too
  EXPECT_EQ(a.at<cv::Vec3b>(400 - 40, 600), b.at<cv::Vec3b>(400 - 40, 600));  // map untouched
}

TEST(VideoExport, PngSequenceAndContactSheet) {
  TempDir dir;
  const Episode e = clamped_episode(25);
  VideoOptions o;
  o.from = 5;
  EXPECT_EQ(export_png_sequence(e, dir.path() / "png", o), 20u);
  const cv::Mat first = cv::imread((dir.path() / "png" / "frame_000005.png").string());
  cv::Mat want;
  VideoComposer(e, {}).compose(5, want);
  ASSERT_EQ(first.size(), want.size());
  EXPECT_EQ(cv::norm(first, want, cv::NORM_INF), 0.0);  // PNG is lossless
  const cv::Size sheet = export_contact_sheet(e, dir.path() / "sheet.png", o, 4, 3, 0.5);
  // Steps 5, 9, ..., 21: 5 tiles in 2 rows of 3.
  EXPECT_EQ(sheet.width, 3 * int(std::lround(want.cols * 0.5)));
  EXPECT_EQ(sheet.height, 2 * int(std::lround(want.rows * 0.5)));
  EXPECT_EQ(cv::imread((dir.path() / "sheet.png").string()).size(), sheet);
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Review of issue 19: each frame's file was claimed just before it was written, so a file in
// the way of frame 12 stopped the export after frames 5..11 had replaced what was there. The
// whole sequence is claimed first: a refusal names every file in the way and writes nothing.
TEST(VideoExport, PngSequenceIsClaimedWholeBeforeAnyFrameIsWritten) {
  TempDir dir;
  const Episode e = clamped_episode(25);
  VideoOptions o;
  o.from = 5;
  const fs::path png = dir.path() / "png";
  ASSERT_EQ(export_png_sequence(e, png, o), 20u);
  const std::string old_frame = file_bytes(png / "frame_000005.png");
  fs::remove(png / "frame_000006.png");
  std::ofstream(png / "frame_000012.png") << "my notes, not a frame";
  std::ofstream(png / "frame_000020.png") << "more notes";
  o.layout.show_hud = !o.layout.show_hud;  // frames that differ from the old ones
  try {
    export_png_sequence(e, png, o);
    FAIL() << "replaced files that are not PNGs";
  } catch (const Error& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("frame_000012.png"), std::string::npos) << m;
    EXPECT_NE(m.find("frame_000020.png"), std::string::npos) << m;
  }
  EXPECT_TRUE(file_bytes(png / "frame_000005.png") == old_frame) << "a frame was replaced";
  EXPECT_FALSE(fs::exists(png / "frame_000006.png")) << "a frame was written";
  EXPECT_EQ(file_bytes(png / "frame_000012.png"), "my notes, not a frame");
}

TEST(VideoExport, ComposingAheadOnASecondThreadWritesTheSameFile) {
  TempDir dir;
  const Episode e = clamped_episode(45);
  VideoOptions inline_opts;
  inline_opts.compose_ahead = false;
  export_video(e, dir.path() / "ahead.mp4", {});
  export_video(e, dir.path() / "inline.mp4", inline_opts);
  const std::string a = file_bytes(dir.path() / "ahead.mp4");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, file_bytes(dir.path() / "inline.mp4"));
  // Another preset is another encoding of the same frames: the preset reaches x264.
  VideoOptions medium;
  medium.preset = "medium";
  export_video(e, dir.path() / "medium.mp4", medium);
  EXPECT_NE(a, file_bytes(dir.path() / "medium.mp4"));
  EXPECT_EQ(ffprobe_stream(dir.path() / "medium.mp4").at("nb_read_frames"), "45");
}

TEST(VideoExport, UnknownPresetIsAnErrorNamingTheFileAndLeavesNothing) {
  TempDir dir;
  const Episode e = clamped_episode(5);
  VideoOptions o;
  o.preset = "warp-speed";
  const fs::path out = dir.path() / "p.mp4";
  try {
    export_video(e, out, o);
    FAIL() << "no error";
  } catch (const Error& err) {
    const std::string msg = err.what();
    EXPECT_EQ(msg.rfind(out.string() + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find("warp-speed"), std::string::npos) << msg;
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(VideoComposer, DefaultLayoutIsEvenAndDecodesBins) {
  const Episode e = clamped_episode(3);
  const cv::Size s = VideoComposer(e, {}).size();
  EXPECT_EQ(s.width % 2, 0);
  EXPECT_EQ(s.height % 2, 0);
  const float hump[5] = {0, 1, 3, 1, 0};
  EXPECT_NEAR(decode_bin_position(hump, 5), 2.0, 1e-9);
  const float skew[5] = {0, 0, 2, 2, 0};
  EXPECT_NEAR(decode_bin_position(skew, 5), 2.5, 1e-9);
  BinLayout bins;
  EXPECT_NEAR(curvature_to_bin_position(0.0, bins), 14.5, 1e-12);
  EXPECT_NEAR(curvature_to_bin_position(bins.kappa_max_per_m, bins), 29.0, 1e-12);
  // Warped bins: the display puts a curvature where the layout's bins have it.
  const BinLayout j = junction_bin_layout();
  EXPECT_NEAR(curvature_to_bin_position(0.0, j), 19.5, 1e-5);
  EXPECT_NEAR(curvature_to_bin_position(j.centre_per_m(33), j), 33.0, 1e-4);
  EXPECT_NEAR(curvature_to_bin_position(-1.0, j), 0.0, 1e-12);
  EXPECT_NEAR(curvature_to_bin_position(0.02, j), j.position(0.02f), 1e-5);
  EXPECT_GT(curvature_to_bin_position(0.02, j), 19.5 + 0.02 / 0.125 * 19.5 + 3);  // not uniform
}

TEST(VideoComposer, TheHudNamesTheRouteCommand) {
  Episode e = make_episode(40);
  // make_episode's commands run in blocks of 10 steps: follow, left, right, straight.
  EXPECT_EQ(hud_command(e, 0), "  cmd follow");
  EXPECT_EQ(hud_command(e, 15), "  cmd LEFT");
  EXPECT_EQ(hud_command(e, 25), "  cmd RIGHT");
  EXPECT_EQ(hud_command(e, 35), "  cmd STRAIGHT");
  // Episodes recorded without commands show none.
  e.commands.clear();
  EXPECT_EQ(hud_command(e, 15), "");
}

}  // namespace
}  // namespace alvinn::datasets
