#include "datasets/episode_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>

#include "common/error.h"
#include "common/text_file.h"
#include "tests/datasets/test_util.h"

namespace alvinn::datasets {
namespace {

namespace fs = std::filesystem;
using testing::make_episode;
using testing::TempDir;

// The message of the alvinn::Error that `f` throws ("" if it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expect_equal(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_EQ(a.cols, b.cols);
  EXPECT_EQ(a.channels, b.channels);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.expert_curvature_per_m, b.expert_curvature_per_m);
  EXPECT_EQ(a.expert_bin, b.expert_bin);
  EXPECT_EQ(a.driver_curvature_per_m, b.driver_curvature_per_m);
  EXPECT_EQ(a.driver_is_expert, b.driver_is_expert);
  EXPECT_EQ(a.driver_output, b.driver_output);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.heading_rad, b.heading_rad);
  EXPECT_EQ(a.speed_mps, b.speed_mps);
  EXPECT_EQ(a.lateral_offset_m, b.lateral_offset_m);
  EXPECT_EQ(a.heading_error_rad, b.heading_error_rad);
  EXPECT_EQ(a.intervention, b.intervention);
  EXPECT_EQ(a.recovery.frames, b.recovery.frames);
  EXPECT_EQ(a.recovery.expert_curvature_per_m, b.recovery.expert_curvature_per_m);
  EXPECT_EQ(a.recovery.expert_bin, b.recovery.expert_bin);
  EXPECT_EQ(a.recovery.shift_m, b.recovery.shift_m);
  EXPECT_EQ(a.recovery.yaw_rad, b.recovery.yaw_rad);
  EXPECT_EQ(a.recovery.source_step, b.recovery.source_step);
  EXPECT_EQ(a.map.points_xy_m, b.map.points_xy_m);
  EXPECT_EQ(a.map.lane_offsets, b.map.lane_offsets);
  EXPECT_EQ(a.map.lane_widths_m, b.map.lane_widths_m);
  EXPECT_EQ(a.traffic.offsets, b.traffic.offsets);
  EXPECT_EQ(a.traffic.boxes, b.traffic.boxes);
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.dagger_iteration, b.dagger_iteration);
  EXPECT_EQ(a.beta, b.beta);
  EXPECT_EQ(a.camera_json, b.camera_json);
  EXPECT_EQ(a.bins.count, b.bins.count);
  EXPECT_EQ(a.bins.kappa_max_per_m, b.bins.kappa_max_per_m);
  EXPECT_EQ(a.bins.sigma_bins, b.bins.sigma_bins);
  EXPECT_EQ(a.bins.warp_knee_per_m, b.bins.warp_knee_per_m);
  EXPECT_EQ(a.control_rate_hz, b.control_rate_hz);
  EXPECT_EQ(a.program_version, b.program_version);
}

TEST(EpisodeFile, RoundTripKeepsEverything) {
  TempDir dir;
  const Episode e = make_episode(150);
  const fs::path p = dir.path() / "e.h5";
  write_episode_file(p, e);
  expect_equal(read_episode_file(p), e);
}

TEST(EpisodeFile, RoundTripWithoutOptionalPartsAndColourFrames) {
  TempDir dir;
  Episode e = make_episode(0, 1, false);
  e.channels = 3;
  std::vector<uint8_t> frame(e.frame_bytes(), 7);
  for (int i = 0; i < 5; ++i) e.append(Step{}, frame);
  const fs::path p = dir.path() / "e.h5";
  write_episode_file(p, e);
  const Episode back = read_episode_file(p);
  expect_equal(back, e);
  EXPECT_EQ(back.channels, 3);
  EXPECT_EQ(back.recovery.count(), 0u);
  EXPECT_EQ(back.map.lanes(), 0u);
}

// True when the file's root has attribute `name` (read with the HDF5 C API, not our reader).
bool has_root_attribute(const fs::path& p, const char* name) {
  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  const htri_t has = H5Aexists(f, name);
  H5Fclose(f);
  return has > 0;
}

TEST(EpisodeFile, WarpedBinLayoutRoundTripsAndUniformFilesStayAsTheyWere) {
  TempDir dir;
  Episode e = make_episode(20, 1, false);
  write_episode_file(dir.path() / "u.h5", e);
  EXPECT_FALSE(has_root_attribute(dir.path() / "u.h5", "bins_warp_knee_per_m"));
  EXPECT_TRUE(read_episode_file(dir.path() / "u.h5").bins.uniform());
  e.bins = junction_bin_layout();
  write_episode_file(dir.path() / "w.h5", e);
  EXPECT_TRUE(has_root_attribute(dir.path() / "w.h5", "bins_warp_knee_per_m"));
  const Episode back = read_episode_file(dir.path() / "w.h5");
  EXPECT_EQ(back.bins, junction_bin_layout());
  EXPECT_EQ(read_episode_header(dir.path() / "w.h5").bins, junction_bin_layout());
  expect_equal(back, e);
}

TEST(EpisodeFile, EmptyEpisodeRoundTrips) {
  TempDir dir;
  const Episode e = make_episode(0, 1, false);
  write_episode_file(dir.path() / "e.h5", e);
  EXPECT_EQ(read_episode_file(dir.path() / "e.h5").steps(), 0u);
}

TEST(EpisodeFile, HeaderReadsAttributesAndSteps) {
  TempDir dir;
  write_episode_file(dir.path() / "e.h5", make_episode(42, 9));
  const EpisodeHeader h = read_episode_header(dir.path() / "e.h5");
  EXPECT_EQ(h.steps, 42u);
  EXPECT_EQ(h.seed, 9u);
  EXPECT_EQ(h.scenario, "test-ring");
  EXPECT_EQ(h.dagger_iteration, 2);
  EXPECT_DOUBLE_EQ(h.beta, 0.5);
}

// The same episode written twice (a second apart, so object times would differ) gives
// byte-identical files: datasets can be compared and hashed.
TEST(EpisodeFile, SameEpisodeGivesIdenticalBytes) {
  TempDir dir;
  const Episode e = make_episode(30);
  write_episode_file(dir.path() / "a.h5", e);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  write_episode_file(dir.path() / "b.h5", e);
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string a = bytes(dir.path() / "a.h5");
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == bytes(dir.path() / "b.h5"));
}

TEST(EpisodeFile, WriteLeavesNoTemporaryAndReplacesOldFile) {
  TempDir dir;
  const fs::path p = dir.path() / "e.h5";
  write_episode_file(p, make_episode(10));
  write_episode_file(p, make_episode(20));
  EXPECT_EQ(read_episode_file(p).steps(), 20u);
  int files = 0;
  for (const auto& f : fs::directory_iterator(dir.path())) {
    ++files;
    EXPECT_FALSE(is_temporary_name(f.path().filename().string()));
  }
  EXPECT_EQ(files, 1);
}

TEST(EpisodeFile, InconsistentEpisodeIsRefusedAndNothingWritten) {
  TempDir dir;
  Episode e = make_episode(10);
  e.speed_mps.pop_back();
  e.expert_bin[3] = 99;
  const std::string msg = error_of([&] { write_episode_file(dir.path() / "e.h5", e); });
  EXPECT_NE(msg.find("pose speed_mps has 9 entries, expected 10"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expert_bin[3] = 99"), std::string::npos) << msg;
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(EpisodeFile, UnwritableFolderNamesTheFile) {
  const std::string msg =
      error_of([] { write_episode_file("/nonexistent-dir/x/e.h5", make_episode(3)); });
  EXPECT_NE(msg.find("/nonexistent-dir/x/e.h5"), std::string::npos) << msg;
}

TEST(EpisodeFile, MissingFileIsRejected) {
  const std::string msg = error_of([] { read_episode_file("/nonexistent/e.h5"); });
  EXPECT_NE(msg.find("/nonexistent/e.h5: no such file"), std::string::npos) << msg;
}

TEST(EpisodeFile, GarbageFileIsRejected) {
  TempDir dir;
  const fs::path p = dir.path() / "garbage.h5";
  std::ofstream(p) << std::string(5000, 'x');
  const std::string msg = error_of([&] { read_episode_file(p); });
  EXPECT_NE(msg.find(p.string() + ": not an HDF5 file"), std::string::npos) << msg;
}

TEST(EpisodeFile, TruncatedFilesAreRejected) {
  TempDir dir;
  const fs::path good = dir.path() / "good.h5";
  write_episode_file(good, make_episode(200));
  const auto size = fs::file_size(good);
  for (double keep : {0.05, 0.3, 0.6, 0.9, 0.99}) {
    const fs::path p = dir.path() / ("cut.h5");
    fs::copy_file(good, p, fs::copy_options::overwrite_existing);
    fs::resize_file(p, uintmax_t(double(size) * keep));
    const std::string msg = error_of([&] { read_episode_file(p); });
    EXPECT_NE(msg.find(p.string() + ": "), std::string::npos) << keep << ": " << msg;
  }
}

TEST(EpisodeFile, CorruptedFrameChunksAreRejected) {
  TempDir dir;
  const fs::path p = dir.path() / "e.h5";
  write_episode_file(p, make_episode(300));
  // Overwrite a stretch in the middle of the file (the compressed frame chunks).
  const auto size = fs::file_size(p);
  {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(size / 2));
    const std::string junk(size / 8, '\xA5');
    f.write(junk.data(), std::streamsize(junk.size()));
  }
  const std::string msg = error_of([&] { read_episode_file(p); });
  EXPECT_NE(msg.find(p.string() + ": "), std::string::npos) << msg;
}

// The episode-file fuzzer's finding: the free-space entry of the global heap (where the
// string attributes live) set to size 0. libhdf5 1.10.8 then loops forever inside H5Aread, so
// the read runs in a child process that is killed after 60 s.
TEST(EpisodeFile, AGlobalHeapLibhdf5WouldLoopOnIsRefused) {
  TempDir dir;
  const fs::path p = dir.path() / "e.h5";
  write_episode_file(p, make_episode(20));
  std::string bytes = read_text_file(p, 1 << 24);
  const std::size_t at = bytes.find("GCOL");
  ASSERT_NE(at, std::string::npos);
  auto field = [&](std::size_t i, std::size_t w) {
    std::uint64_t v = 0;
    for (std::size_t k = w; k-- > 0;) v = (v << 8) | static_cast<unsigned char>(bytes[i + k]);
    return v;
  };
  std::size_t q = at + 16;
  while (field(q, 2) != 0) q += 16 + (field(q + 8, 8) + 7) / 8 * 8;  // to the free space
  for (int k = 0; k < 8; ++k) bytes[q + 8 + k] = 0;
  write_file_atomically(p, bytes);

  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    const std::string msg = error_of([&] { read_episode_file(p); });
    (void)!write(fds[1], msg.data(), msg.size());
    _exit(0);
  }
  close(fds[1]);
  std::string msg;
  bool ended = false;
  for (int i = 0; i < 600 && !ended; ++i) {
    int status = 0;
    ended = waitpid(child, &status, WNOHANG) == child;
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!ended) {
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
  }
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) msg.append(buf, std::size_t(n));
  close(fds[0]);
  ASSERT_TRUE(ended) << "reading the file did not end in 60 s";
  EXPECT_NE(msg.find(p.string() + ": corrupt HDF5 file (global heap collection at byte "),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("which never moves on to the next object"), std::string::npos) << msg;
}

// Writes an HDF5 file with one dataset and, optionally, our format attributes.
void write_foreign(const fs::path& p, const char* format, int version) {
  hid_t f = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  hsize_t dims[1] = {4};
  hid_t space = H5Screate_simple(1, dims, nullptr);
  hid_t set =
      H5Dcreate2(f, "data", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const double values[4] = {1, 2, 3, 4};
  H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
  if (format) {
    hid_t scalar = H5Screate(H5S_SCALAR);
    hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, H5T_VARIABLE);
    hid_t a = H5Acreate2(f, "format", str, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, str, &format);
    H5Aclose(a);
    a = H5Acreate2(f, "format_version", H5T_NATIVE_INT32, scalar, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT32, &version);
    H5Aclose(a);
    H5Tclose(str);
    H5Sclose(scalar);
  }
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(f);
}

TEST(EpisodeFile, ForeignHdf5FileIsRejected) {
  TempDir dir;
  const fs::path p = dir.path() / "foreign.h5";
  write_foreign(p, nullptr, 0);
  const std::string msg = error_of([&] { read_episode_file(p); });
  EXPECT_NE(msg.find(p.string() + ": not an alvinn episode file"), std::string::npos) << msg;
  write_foreign(p, "someone-else", 1);
  EXPECT_NE(error_of([&] { read_episode_header(p); }).find("format is 'someone-else'"),
            std::string::npos);
}

TEST(EpisodeFile, OtherFormatVersionIsRejected) {
  TempDir dir;
  const fs::path p = dir.path() / "v2.h5";
  write_foreign(p, kEpisodeFormatName, kEpisodeFormatVersion + 1);
  const std::string msg = error_of([&] { read_episode_file(p); });
  EXPECT_NE(msg.find("episode format version 2, this program reads version 1"), std::string::npos)
      << msg;
}

TEST(EpisodeFile, OurFormatWithMissingDatasetsListsThemAll) {
  TempDir dir;
  const fs::path p = dir.path() / "hollow.h5";
  write_foreign(p, kEpisodeFormatName, kEpisodeFormatVersion);
  const std::string msg = error_of([&] { read_episode_file(p); });
  for (const char* what : {"missing dataset 'frames'", "missing dataset 'time_s'",
                           "missing dataset 'expert_bin'", "missing attribute 'seed'"})
    EXPECT_NE(msg.find(what), std::string::npos) << what << " in " << msg;
}

// Replaces dataset `name` of episode file `p` by a 1-D one of `n` elements of `type` that is
// never written (HDF5 then stores nothing and reads the fill value).
void replace_by_unwritten_dataset(const fs::path& p, const char* name, hid_t type, hsize_t n) {
  hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  H5Ldelete(f, name, H5P_DEFAULT);
  hid_t space = H5Screate_simple(1, &n, nullptr);
  H5Dclose(H5Dcreate2(f, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  H5Sclose(space);
  H5Fclose(f);
}

TEST(EpisodeFile, WrongDtypeAndLengthAreRejected) {
  TempDir dir;
  const fs::path p = dir.path() / "e.h5";
  write_episode_file(p, make_episode(10));
  replace_by_unwritten_dataset(p, "expert_bin", H5T_NATIVE_FLOAT, 10);
  replace_by_unwritten_dataset(p, "pose_x_m", H5T_NATIVE_DOUBLE, 7);
  const std::string msg = error_of([&] { read_episode_file(p); });
  EXPECT_NE(msg.find("dataset 'expert_bin' has the wrong element type"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dataset 'pose_x_m' has 7 entries, expected 10"), std::string::npos) << msg;
}

// Issue 19, item 9: a dataset's size is what the file says, so it is checked against what
// the file stores before anything is allocated: a 30 KB file whose never-written 'pose_x_m'
// claims 10^8 doubles made the reader allocate 800 MB (and read fill values) before it found
// the length wrong.
TEST(EpisodeFile, ADatasetClaimingMoreThanTheFileStoresIsRejectedBeforeAllocating) {
  TempDir dir;
  const fs::path p = dir.path() / "e.h5";
  write_episode_file(p, make_episode(10));
  replace_by_unwritten_dataset(p, "pose_x_m", H5T_NATIVE_DOUBLE, 100000000);
  ASSERT_LT(fs::file_size(p), 100000u);
  const std::string msg = error_of([&] { read_episode_file(p); });
  EXPECT_EQ(msg.rfind(p.string() + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("dataset 'pose_x_m' claims 800000000 bytes, more than its 0 stored bytes"),
            std::string::npos)
      << msg;
}

}  // namespace
}  // namespace alvinn::datasets
