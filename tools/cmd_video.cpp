// `alvinn video EPISODE.h5`: what the car saw and what it decided, as an H.264 MP4, a PNG
// sequence or a contact sheet (datasets/video_export.h); optionally with a model's saliency
// (tools/saliency/saliency.h) blended over the camera view.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "common/error.h"
#include "common/output_files.h"
#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "datasets/video_export.h"
#include "tools/cli_options.h"
#include "tools/commands.h"
#include "tools/saliency/saliency.h"

namespace alvinn::tools {

namespace {

struct VideoArgs {
  std::string episode, out, compare, png_dir, contact_sheet, codec = "avc1";
  std::string saliency, saliency_method = "occlusion", preset = "ultrafast";
  double speed = 1.0;
  int scale = 8, columns = 6;
  size_t from = 0, to = SIZE_MAX, every = 10;
  bool no_map = false, no_bins = false, no_hud = false;
};

void run_video(const VideoArgs& a) {
  namespace ds = alvinn::datasets;
  // Every output before any work: writable folders, and files replaced only by their kind.
  const bool images = !a.png_dir.empty() || !a.contact_sheet.empty();
  const std::filesystem::path out = a.out.empty()
                                        ? std::filesystem::path(a.episode).replace_extension(".mp4")
                                        : std::filesystem::path(a.out);
  if (!a.out.empty() || !images) claim_output_file(out, kVideoFileKind);
  if (!a.contact_sheet.empty()) claim_output_file(a.contact_sheet, kPngFileKind);
  if (!a.png_dir.empty()) make_writable_folder(a.png_dir);
  const ds::Episode episode = ds::read_episode_file_checked(a.episode);
  ds::Episode other;
  if (!a.compare.empty()) other = ds::read_episode_file_checked(a.compare);
  const ds::Episode* compare = a.compare.empty() ? nullptr : &other;
  ds::VideoOptions o;
  o.layout.scale = a.scale;
  o.layout.show_map = !a.no_map;
  o.layout.show_bins = !a.no_bins;
  o.layout.show_hud = !a.no_hud;
  o.speed = a.speed;
  o.from = a.from;
  o.to = a.to;
  o.fourcc = a.codec;
  o.preset = a.preset;
  if (!a.saliency.empty()) {
    SaliencyOptions so;
    so.method = parse_saliency_method(a.saliency_method, "--saliency-method");
    if (!std::filesystem::exists(a.saliency)) throw Error(a.saliency, "no such model file");
    o.saliency = saliency_function(std::make_shared<Saliency>(a.saliency, so));
  }
  // Every frame file of the sequence too, now that the episode says which (before the video).
  if (!a.png_dir.empty()) ds::claim_png_sequence(ds::FrameSource(episode, o, compare), a.png_dir);
  if (!a.out.empty() || !images) {
    const ds::VideoStats st = ds::export_video(episode, out, o, compare);
    std::printf("wrote %s: %zu frames, %dx%d px, %.1f frames/s\n", out.c_str(), st.frames,
                st.size.width, st.size.height, st.fps);
  }
  if (!a.png_dir.empty()) {
    const size_t n = ds::export_png_sequence(episode, a.png_dir, o, compare);
    std::printf("wrote %zu PNG frames to %s\n", n, a.png_dir.c_str());
  }
  if (!a.contact_sheet.empty()) {
    const cv::Size s = ds::export_contact_sheet(episode, a.contact_sheet, o, a.every, a.columns);
    std::printf("wrote %s: contact sheet %dx%d px (every %zu steps)\n", a.contact_sheet.c_str(),
                s.width, s.height, a.every);
  }
}

}  // namespace

void register_video(CLI::App& app) {
  auto args = std::make_shared<VideoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "video", "Render an episode file as an MP4 (camera view, ALVINN's output display, map, HUD)");
  cmd->add_option("episode", args->episode, "Episode file (.h5)")->required();
  add_out_option(cmd, args->out, "Output MP4 (default: EPISODE with .mp4)", false, "-o,--out");
  cmd->add_option("--speed", args->speed, "Playback speed-up: fps = control rate x SPEED")
      ->check(CLI::PositiveNumber);
  add_scale_option(cmd, args->scale, 40);
  cmd->add_flag("--no-map", args->no_map, "Hide the bird's-eye map");
  cmd->add_flag("--no-bins", args->no_bins, "Hide ALVINN's output display");
  cmd->add_flag("--no-hud", args->no_hud, "Hide the text HUD");
  cmd->add_option("--from", args->from, "First step");
  cmd->add_option("--to", args->to, "One past the last step");
  cmd->add_option("--compare", args->compare,
                  "Second episode (same scenario and seed) shown side by side");
  cmd->add_option("--png-dir", args->png_dir, "Also write the frames as PNGs into DIR");
  cmd->add_option("--contact-sheet", args->contact_sheet,
                  "Also write every K-th frame tiled into one PNG");
  cmd->add_option("--every", args->every, "Step K between contact-sheet tiles")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--columns", args->columns, "Contact-sheet columns")->check(CLI::PositiveNumber);
  cmd->add_option(
      "--codec", args->codec,
      "FourCC: avc1 (H.264 through libx264, default), or mp4v / FFV1 (.mkv) through OpenCV");
  cmd->add_option("--preset", args->preset,
                  "x264 preset of avc1: ultrafast (default, fastest), superfast, veryfast (3x "
                  "smaller files), ..., medium (OpenCV's), ..., veryslow")
      ->capture_default_str();
  cmd->add_option("--saliency", args->saliency,
                  "Model file whose saliency (which pixels moved its steering) is blended "
                  "over the camera view as a heat map (red = mattered most in that frame)");
  cmd->add_option("--saliency-method", args->saliency_method,
                  "occlusion: slide a 6x6 mean-grey patch (default); gradient: nudge each "
                  "pixel by +-16 grey levels (central differences)")
      ->check(CLI::IsMember({"occlusion", "gradient"}))
      ->capture_default_str();
  cmd->callback([args]() { run_video(*args); });
}

}  // namespace alvinn::tools
