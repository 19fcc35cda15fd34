#include "datasets/minari_export.h"

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/text_file.h"
#include "datasets/episode.h"
#include "datasets/hdf5_writer.h"
#include "datasets/manifest.h"

namespace alvinn::datasets {

namespace fs = std::filesystem;

namespace {

// The Minari release whose hdf5 storage layout this writes (metadata.json "minari_version").
constexpr const char* kMinariVersion = "0.5.0";

// Minari's serialisation of a gymnasium Box (minari/serialization.py): type, dtype, shape,
// and low/high per element, as JSON text.
std::string box_json(const std::vector<int>& shape, const char* dtype, double low, double high) {
  // low/high nested like the box's shape, as numpy's tolist() gives them.
  std::function<nlohmann::json(std::size_t, double)> nest = [&](std::size_t axis, double v) {
    nlohmann::json a = nlohmann::json::array();
    for (int i = 0; i < shape[axis]; ++i)
      a.push_back(axis + 1 == shape.size() ? nlohmann::json(v) : nest(axis + 1, v));
    return a;
  };
  const nlohmann::json box = {{"type", "Box"},
                              {"dtype", dtype},
                              {"shape", shape},
                              {"low", nest(0, low)},
                              {"high", nest(0, high)}};
  return box.dump();
}

// One episode as the group episode_<id>.
void write_episode(H5Writer& w, const Episode& e, std::size_t id, const std::string& source,
                   MinariActions actions) {
  const std::string g = "episode_" + std::to_string(id);
  const hsize_t n = e.steps(), t = n - 1;
  w.group(g);
  std::vector<hsize_t> obs_dims = {n, hsize_t(e.rows), hsize_t(e.cols)};
  if (e.channels > 1) obs_dims.push_back(hsize_t(e.channels));
  w.dataset(g + "/observations", H5T_NATIVE_UINT8, obs_dims, e.frames.data(), 64);
  const auto& curvature =
      actions == MinariActions::kExpert ? e.expert_curvature_per_m : e.driver_curvature_per_m;
  w.dataset(g + "/actions", H5T_NATIVE_DOUBLE, {t, 1}, curvature.data());
  std::vector<double> rewards(t);
  const double step_s = 1.0 / e.control_rate_hz;
  for (hsize_t i = 0; i < t; ++i) rewards[i] = e.speed_mps[i] * step_s;
  w.vector1(g + "/rewards", H5T_NATIVE_DOUBLE, rewards);
  // numpy's bool is HDF5's 8-bit enum FALSE/TRUE as h5py writes it.
  H5Handle boolean(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  const int8_t no = 0, yes = 1;
  if (!boolean.ok() || H5Tenum_insert(boolean, "FALSE", &no) < 0 ||
      H5Tenum_insert(boolean, "TRUE", &yes) < 0)
    w.fail("cannot make the boolean type");
  std::vector<int8_t> terminations(t, 0), truncations(t, 0);
  if (t > 0) truncations.back() = 1;
  w.vector1(g + "/terminations", boolean, terminations);
  w.vector1(g + "/truncations", boolean, truncations);

  w.group(g + "/infos");
  const std::string in = g + "/infos/";
  w.vector1(in + "expert_curvature_per_m", H5T_NATIVE_DOUBLE, e.expert_curvature_per_m);
  w.vector1(in + "expert_bin", H5T_NATIVE_INT32, e.expert_bin);
  w.vector1(in + "driver_curvature_per_m", H5T_NATIVE_DOUBLE, e.driver_curvature_per_m);
  w.vector1(in + "driver_is_expert", H5T_NATIVE_UINT8, e.driver_is_expert);
  w.vector1(in + "intervention", H5T_NATIVE_UINT8, e.intervention);
  // The route command of every step (follow-lane, 0, for episodes recorded without them).
  std::vector<uint8_t> commands(e.steps());
  for (size_t i = 0; i < e.steps(); ++i) commands[i] = e.command(i);
  w.vector1(in + "commands", H5T_NATIVE_UINT8, commands);
  w.vector1(in + "lateral_offset_m", H5T_NATIVE_DOUBLE, e.lateral_offset_m);
  w.vector1(in + "heading_error_rad", H5T_NATIVE_DOUBLE, e.heading_error_rad);
  w.vector1(in + "pose_x_m", H5T_NATIVE_DOUBLE, e.x_m);
  w.vector1(in + "pose_y_m", H5T_NATIVE_DOUBLE, e.y_m);
  w.vector1(in + "pose_heading_rad", H5T_NATIVE_DOUBLE, e.heading_rad);
  w.vector1(in + "pose_speed_mps", H5T_NATIVE_DOUBLE, e.speed_mps);
  w.vector1(in + "time_s", H5T_NATIVE_DOUBLE, e.time_s);

  const int64_t id64 = int64_t(id), steps64 = int64_t(t);
  w.attribute("id", H5T_NATIVE_INT64, &id64, g);
  w.attribute("total_steps", H5T_NATIVE_INT64, &steps64, g);
  // Minari's seed is a Python int stored as int64; ours are far below 2^63.
  if (e.seed <= uint64_t(std::numeric_limits<int64_t>::max())) {
    const int64_t seed = int64_t(e.seed);
    w.attribute("seed", H5T_NATIVE_INT64, &seed, g);
  }
  w.attribute("scenario", e.scenario, g);
  w.attribute("dagger_iteration", H5T_NATIVE_INT32, &e.dagger_iteration, g);
  w.attribute("beta", H5T_NATIVE_DOUBLE, &e.beta, g);
  w.attribute("control_rate_hz", H5T_NATIVE_DOUBLE, &e.control_rate_hz, g);
  w.attribute("source", source, g);
}

}  // namespace

const char* minari_actions_name(MinariActions actions) {
  return actions == MinariActions::kExpert ? "expert" : "driver";
}

MinariSummary export_minari(const std::vector<fs::path>& dataset_dirs, const fs::path& out,
                            const MinariOptions& options,
                            const std::function<void(std::size_t, std::size_t)>& progress) {
  // Every manifest first: a bad source fails before anything is written.
  std::vector<Manifest> manifests;
  std::size_t total = 0;
  for (const fs::path& dir : dataset_dirs) {
    manifests.push_back(read_manifest(dir));
    total += manifests.back().episodes.size();
  }
  if (total == 0) {
    std::string names;
    for (const fs::path& dir : dataset_dirs) names += (names.empty() ? "" : ", ") + dir.string();
    throw Error(names.empty() ? out.string() : names, "no counted episodes to export");
  }
  const fs::path data = out / "data";
  fs::create_directories(data);
  MinariSummary summary;
  int rows = 0, cols = 0, channels = 0;
  BinLayout bins;
  std::size_t done = 0;
  write_hdf5_file_atomically(data / "main_data.hdf5", [&](H5Writer& w) {
    for (std::size_t d = 0; d < dataset_dirs.size(); ++d) {
      for (const ManifestEntry& entry : manifests[d].episodes) {
        // Read while the export is open (hdf5_mutex() is recursive): one episode in memory
        // at a time.
        const Episode e = read_counted_episode(dataset_dirs[d], entry);
        const std::string source = (dataset_dirs[d] / entry.file).string();
        if (e.steps() < 2) {
          ++summary.skipped;
        } else {
          if (summary.episodes == 0) {
            rows = e.rows, cols = e.cols, channels = e.channels, bins = e.bins;
          } else if (e.rows != rows || e.cols != cols || e.channels != channels) {
            throw Error(source, "frames of " + std::to_string(e.rows) + "x" +
                                    std::to_string(e.cols) + "x" + std::to_string(e.channels) +
                                    ", the episodes before it have " + std::to_string(rows) + "x" +
                                    std::to_string(cols) + "x" + std::to_string(channels) +
                                    " (one Minari dataset has one observation space)");
          }
          write_episode(w, e, summary.episodes, source, options.actions);
          ++summary.episodes;
          summary.transitions += e.steps() - 1;
        }
        if (progress) progress(++done, total);
      }
    }
  });
  if (summary.episodes == 0)
    throw Error(dataset_dirs.front().string(), "no episode of at least 2 steps to export (" +
                                                   std::to_string(summary.skipped) +
                                                   " shorter ones)");

  std::vector<int> obs_shape = {rows, cols};
  if (channels > 1) obs_shape.push_back(channels);
  nlohmann::json meta = {
      {"dataset_id", options.dataset_id},
      {"total_episodes", summary.episodes},
      {"total_steps", summary.transitions},
      {"data_format", "hdf5"},
      {"observation_space", box_json(obs_shape, "uint8", 0, 255)},
      {"action_space", box_json({1}, "float64", -kMaxLabelCurvaturePerM, kMaxLabelCurvaturePerM)},
      {"minari_version", kMinariVersion},
      {"author", {"alvinn " ALVINN_VERSION}},
      {"algorithm_name", options.actions == MinariActions::kExpert
                             ? "scripted expert labels (alvinn)"
                             : "alvinn driver (expert or learner, see infos/driver_is_expert)"},
      {"description", options.description},
      {"actions", minari_actions_name(options.actions)},
      {"actions_unit", "curvature [1/m], positive to the left"},
      {"rewards_unit", "metres driven in the step [m]"},
      {"bins",
       {{"count", bins.count},
        {"kappa_max_per_m", bins.kappa_max_per_m},
        {"sigma_bins", bins.sigma_bins},
        {"warp_knee_per_m", bins.warp_knee_per_m}}}};
  write_file_atomically(data / "metadata.json", meta.dump(2) + "\n");
  return summary;
}

}  // namespace alvinn::datasets
