// `alvinn video --saliency` and `alvinn drive --video` end to end with the built binary:
// the saliency heat map shows on the camera view (and nowhere else) of the composed frames;
// a driven episode's MP4 has one frame per step (ffprobe and OpenCV), a map with roads, and
// bad input fails clearly without leaving a video behind.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>

#include "datasets/episode_file.h"
#include "datasets/manifest.h"
#include "nets/model.h"
#include "nets/model_file.h"
#include "tests/alvinn_binary.h"
#include "tests/datasets/test_util.h"

namespace fs = std::filesystem;

namespace alvinn {
namespace {

const std::string kAlvinn = alvinn::testing::alvinn_binary();

struct Result {
  int code = -1;
  std::string output;
};

Result run(const std::string& cmd_line) {
  const std::string cmd = cmd_line + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  Result r;
  char buf[4096];
  while (pipe && std::fgets(buf, sizeof buf, pipe)) r.output += buf;
  const int st = pipe ? ::pclose(pipe) : -1;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

Result alvinn(const std::string& args) { return run("cd / && '" + kAlvinn + "' " + args); }

// A scratch folder in the build tree, removed at the end of the test.
class Scratch {
 public:
  explicit Scratch(const std::string& name)
      : path_(fs::path(ALVINN_BINARY_DIR) / "test-scratch" /
              ("video-cmd-" + name + "-" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// An episode file and a model that takes its frames (ALVINN's MLP, random weights).
void write_inputs(const Scratch& dir) {
  datasets::Episode e = datasets::testing::make_episode(12);
  // Labels within the bins whatever the default layout's range is.
  for (auto& b : e.expert_bin) b = std::clamp(b, 0, e.bins.count - 1);
  datasets::write_episode_file(dir.file("ep.h5"), e);
  nets::save_model(nets::make_model("mlp", nets::HeadKind::kBins, {}, {}, 3, "test"),
                   dir.file("mlp.alv"));
}

nlohmann::json ffprobe_stream(const std::string& file) {
  const Result r = run("ffprobe -v error -count_frames -show_streams -of json '" + file + "'");
  return nlohmann::json::parse(r.output).at("streams").at(0);
}

// The default layout at scale 8 of a 30x32 episode: HUD 36 px, camera 256x240 under it, the
// map to the right of the camera and the output display.
const cv::Rect kCamera(0, 36, 256, 240);
const cv::Rect kMap(256, 36, 360, 360);

TEST(VideoCommand, SaliencyHeatShowsOnTheCameraViewOnly) {
  Scratch dir("saliency");
  write_inputs(dir);
  for (const char* method : {"occlusion", "gradient"}) {
    const std::string plain = dir.file(std::string("plain-") + method);
    const std::string heat = dir.file(std::string("heat-") + method);
    const std::string range = " --from 4 --to 6 --png-dir ";
    Result r = alvinn("video " + dir.file("ep.h5") + range + plain);
    ASSERT_EQ(r.code, 0) << r.output;
    r = alvinn("video " + dir.file("ep.h5") + " --saliency " + dir.file("mlp.alv") +
               " --saliency-method " + method + range + heat);
    ASSERT_EQ(r.code, 0) << r.output;
    const cv::Mat a = cv::imread(plain + "/frame_000005.png");
    const cv::Mat b = cv::imread(heat + "/frame_000005.png");
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(a.size(), b.size());
    cv::Mat diff;
    cv::absdiff(a(kCamera), b(kCamera), diff);
    const cv::Scalar m = cv::mean(diff);
    EXPECT_GT(m[0] + m[1] + m[2], 30.0) << method;  // the heat map is plainly visible
    EXPECT_EQ(cv::norm(a(kMap), b(kMap), cv::NORM_INF), 0.0) << method;
  }
}

TEST(VideoCommand, SaliencyWithABadModelOrMethodFailsWithoutAVideo) {
  Scratch dir("saliency-bad");
  write_inputs(dir);
  const std::string out = dir.file("x.mp4");
  Result r = alvinn("video " + dir.file("ep.h5") + " -o " + out + " --saliency " +
                    dir.file("missing.alv"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(dir.file("missing.alv")), std::string::npos) << r.output;
  r = alvinn("video " + dir.file("ep.h5") + " -o " + out + " --saliency " + dir.file("mlp.alv") +
             " --saliency-method lime");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("saliency-method"), std::string::npos) << r.output;
  // A colour model cannot explain gray frames: the error names the model file.
  nets::InputSpec rgb;
  rgb.channels = 3;
  nets::save_model(nets::make_model("mlp:C=3", nets::HeadKind::kBins, {}, rgb, 3, "test"),
                   dir.file("rgb.alv"));
  r = alvinn("video " + dir.file("ep.h5") + " -o " + out + " --saliency " + dir.file("rgb.alv"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(dir.file("rgb.alv") + ": saliency"), std::string::npos) << r.output;
  for (const auto& f : fs::directory_iterator(dir.path()))
    EXPECT_NE(f.path().extension(), ".mp4") << f.path();  // no partial video either
}

// A dataset's episode is checked against its manifest before libhdf5 parses it (libhdf5
// 1.10.8 over-reads on some corrupt files, docs/RELIABILITY.md): one changed byte is an error
// naming the file, and no video is written.
TEST(VideoCommand, ADamagedEpisodeOfADatasetIsRefusedByItsManifestHash) {
  Scratch dir("dataset-damaged");
  datasets::Episode e = datasets::testing::make_episode(12);
  for (auto& b : e.expert_bin) b = std::clamp(b, 0, e.bins.count - 1);
  const std::string file = datasets::DatasetWriter(dir.path()).add(e, "ep.h5").file;
  const std::string ep = dir.file(file), out = dir.file("v.mp4");
  EXPECT_EQ(alvinn("video " + ep + " -o " + out).code, 0);  // intact: the video is made
  fs::remove(out);
  {
    std::fstream f(ep, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(std::streamoff(fs::file_size(ep) / 2));
    const char c = static_cast<char>(f.peek());
    f.seekp(std::streamoff(fs::file_size(ep) / 2));
    f.put(static_cast<char>(c ^ 0x5a));
  }
  const Result r = alvinn("video " + ep + " -o " + out);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(ep + ": contents differ from the manifest's hash"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(VideoCommand, DriveWritesTheEpisodeVideoWithOneFramePerStep) {
  Scratch dir("drive");
  write_inputs(dir);
  const std::string out = dir.file("run");
  const std::string video = dir.file("videos/drive.mp4");  // the folder is made
  const Result r = alvinn("drive --scenario oval --length-m 100 --policy " + dir.file("mlp.alv") +
                          " --video " + video + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("video: " + video), std::string::npos) << r.output;
  std::ifstream in(out + "/stats.json");
  const auto stats = nlohmann::json::parse(in);
  const int steps = stats["episodes"][0]["metrics"]["steps"].get<int>();
  ASSERT_GT(steps, 20);
  const auto s = ffprobe_stream(video);
  EXPECT_EQ(s.at("codec_name"), "h264");
  EXPECT_EQ(s.at("nb_read_frames"), std::to_string(steps));
  EXPECT_EQ(s.at("r_frame_rate"), "10/1");  // the oval's control rate
  EXPECT_EQ(s.at("width").get<int>(), 616);
  // 396 + the HUD's third line (the infractions, 16 px) that a drive's recording now has.
  EXPECT_EQ(s.at("height").get<int>(), 412);
  cv::VideoCapture cap(video, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  cv::Mat f, first;
  int n = 0;
  while (cap.read(f)) {
    if (n++ == 0) first = f.clone();
  }
  EXPECT_EQ(n, steps);
  // The map shows the road network: road grey next to the grass.
  cv::Mat grey;
  cv::inRange(first(kMap), cv::Scalar(80, 80, 80), cv::Scalar(105, 105, 105), grey);
  EXPECT_GT(cv::countNonZero(grey), 500);
  // The camera view is the rendered scene, not an empty panel.
  cv::Scalar mean, dev;
  cv::meanStdDev(first(kCamera), mean, dev);
  EXPECT_GT(dev[0], 5.0);
}

TEST(VideoCommand, DriveWithTheExpertAndSeveralEpisodesNamesOneVideoEach) {
  Scratch dir("drive-expert");
  const std::string video = dir.file("e.mp4");
  const Result r = alvinn(
      "drive --scenario oval --length-m 40 --episodes 2 --workers 2 --quiet "
      "--video " +
      video + " --out " + dir.file("run"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(video));
  for (const char* name : {"e_000.mp4", "e_001.mp4"}) {
    const auto s = ffprobe_stream(dir.file(name));
    EXPECT_EQ(s.at("codec_name"), "h264") << name;
  }
}

TEST(VideoCommand, DriveWithAnUnwritableVideoFolderFailsBeforeDriving) {
  Scratch dir("drive-bad");
  std::ofstream(dir.file("file")) << "x";
  const Result r = alvinn("drive --scenario oval --length-m 40 --video " + dir.file("file/v.mp4") +
                          " --out " + dir.file("run"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find(dir.file("file/v.mp4")), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.file("run")));
}

}  // namespace
}  // namespace alvinn
