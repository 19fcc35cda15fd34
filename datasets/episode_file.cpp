// Episode files through HDF5's C API (the shared handle, writer and error text are in
// datasets/hdf5_writer.h). HDF5's automatic error printing is turned off and its error stack
// is translated into alvinn::Error messages naming the file.

#include "datasets/episode_file.h"

#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <optional>
#include <system_error>
#include <utility>

#include "common/error.h"
#include "common/problems.h"
#include "common/text_file.h"
#include "datasets/hdf5_global_heap.h"
#include "datasets/hdf5_writer.h"

namespace alvinn::datasets {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- writing

void write_contents(H5Writer& w, const Episode& e) {
  const hsize_t n = e.steps(), r = hsize_t(e.rows), c = hsize_t(e.cols), ch = hsize_t(e.channels);
  w.dataset("frames", H5T_NATIVE_UINT8, {n, r, c, ch}, e.frames.data(), 64);
  w.vector1("time_s", H5T_NATIVE_DOUBLE, e.time_s);
  w.vector1("expert_curvature_per_m", H5T_NATIVE_DOUBLE, e.expert_curvature_per_m);
  w.vector1("expert_bin", H5T_NATIVE_INT32, e.expert_bin);
  w.vector1("driver_curvature_per_m", H5T_NATIVE_DOUBLE, e.driver_curvature_per_m);
  w.vector1("driver_is_expert", H5T_NATIVE_UINT8, e.driver_is_expert);
  if (!e.driver_output.empty())
    w.dataset("driver_output", H5T_NATIVE_FLOAT, {n, hsize_t(e.bins.count)}, e.driver_output.data(),
              256);
  w.vector1("pose_x_m", H5T_NATIVE_DOUBLE, e.x_m);
  w.vector1("pose_y_m", H5T_NATIVE_DOUBLE, e.y_m);
  w.vector1("pose_heading_rad", H5T_NATIVE_DOUBLE, e.heading_rad);
  w.vector1("pose_speed_mps", H5T_NATIVE_DOUBLE, e.speed_mps);
  w.vector1("lateral_offset_m", H5T_NATIVE_DOUBLE, e.lateral_offset_m);
  w.vector1("heading_error_rad", H5T_NATIVE_DOUBLE, e.heading_error_rad);
  w.vector1("intervention", H5T_NATIVE_UINT8, e.intervention);
  if (!e.infractions.empty()) w.vector1("infractions", H5T_NATIVE_UINT8, e.infractions);
  if (!e.commands.empty()) w.vector1("commands", H5T_NATIVE_UINT8, e.commands);

  if (e.recovery.count() > 0) {
    const auto& rv = e.recovery;
    w.group("recovery");
    w.dataset("recovery/frames", H5T_NATIVE_UINT8, {hsize_t(rv.count()), r, c, ch},
              rv.frames.data(), 64);
    w.vector1("recovery/expert_curvature_per_m", H5T_NATIVE_DOUBLE, rv.expert_curvature_per_m);
    w.vector1("recovery/expert_bin", H5T_NATIVE_INT32, rv.expert_bin);
    w.vector1("recovery/shift_m", H5T_NATIVE_DOUBLE, rv.shift_m);
    w.vector1("recovery/yaw_rad", H5T_NATIVE_DOUBLE, rv.yaw_rad);
    w.vector1("recovery/source_step", H5T_NATIVE_INT32, rv.source_step);
  }
  if (e.map.lanes() > 0) {
    w.group("map");
    w.dataset("map/points_xy_m", H5T_NATIVE_DOUBLE, {hsize_t(e.map.points_xy_m.size() / 2), 2},
              e.map.points_xy_m.data());
    w.vector1("map/lane_offsets", H5T_NATIVE_INT32, e.map.lane_offsets);
    w.vector1("map/lane_widths_m", H5T_NATIVE_DOUBLE, e.map.lane_widths_m);
  }
  if (!e.traffic.offsets.empty()) {
    w.group("traffic");
    w.vector1("traffic/offsets", H5T_NATIVE_INT32, e.traffic.offsets);
    w.dataset("traffic/boxes", H5T_NATIVE_DOUBLE, {hsize_t(e.traffic.boxes.size() / 5), 5},
              e.traffic.boxes.data(), 4096);
  }

  w.attribute("format", std::string(kEpisodeFormatName));
  const int32_t version = kEpisodeFormatVersion;
  w.attribute("format_version", H5T_NATIVE_INT32, &version);
  w.attribute("scenario", e.scenario);
  w.attribute("seed", H5T_NATIVE_UINT64, &e.seed);
  w.attribute("dagger_iteration", H5T_NATIVE_INT32, &e.dagger_iteration);
  w.attribute("beta", H5T_NATIVE_DOUBLE, &e.beta);
  w.attribute("camera_json", e.camera_json);
  const int32_t bins_n = e.bins.count;
  const double kappa_max = e.bins.kappa_max_per_m, sigma = e.bins.sigma_bins;
  w.attribute("bins_n", H5T_NATIVE_INT32, &bins_n);
  w.attribute("bins_kappa_max_per_m", H5T_NATIVE_DOUBLE, &kappa_max);
  w.attribute("bins_sigma_bins", H5T_NATIVE_DOUBLE, &sigma);
  // Only for warped bins: a uniform layout's file stays as it was before the warp.
  if (!e.bins.uniform()) {
    const double knee = e.bins.warp_knee_per_m;
    w.attribute("bins_warp_knee_per_m", H5T_NATIVE_DOUBLE, &knee);
  }
  w.attribute("control_rate_hz", H5T_NATIVE_DOUBLE, &e.control_rate_hz);
  w.attribute("program_version", e.program_version);
  if (!e.plan.empty()) w.attribute("plan", e.plan);
  if (!e.driver.empty()) w.attribute("driver", e.driver);
}

// ---------------------------------------------------------------- reading

// Limits of what a file may make the reader allocate: a dataset decodes to at most
// kMaxDatasetBytes, and beyond kSmallDatasetBytes to at most kMaxInflation times the bytes it
// stores (deflate's best is ~1032:1; a dataset never written stores nothing and reads as its
// fill value, harmless while small), so a small file never claims a large allocation; a
// string attribute is at most kMaxStringBytes.
constexpr hsize_t kMaxDatasetBytes = hsize_t{1} << 32;
constexpr hsize_t kSmallDatasetBytes = hsize_t{1} << 20;
constexpr hsize_t kMaxInflation = 1100;
constexpr size_t kMaxStringBytes = size_t{1} << 20;

class Reader {
 public:
  Reader(hid_t file, std::string path, std::uintmax_t file_bytes)
      : file_(file), path_(std::move(path)), file_bytes_(file_bytes) {}

  std::vector<std::string> problems;

  bool has(const std::string& name) const {
    // H5Lexists needs every intermediate group to exist.
    size_t slash = name.find('/');
    while (slash != std::string::npos) {
      if (H5Lexists(file_, name.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) return false;
      slash = name.find('/', slash + 1);
    }
    return H5Lexists(file_, name.c_str(), H5P_DEFAULT) > 0;
  }

  // Reads dataset `name` of element class/size into `out` (converted to `mem_type`).
  // Returns its dims, or nothing (and records a problem) when it is missing or unfit.
  template <class T>
  std::optional<std::vector<hsize_t>> read(const std::string& name, hid_t mem_type, H5T_class_t cls,
                                           int rank, std::vector<T>& out) {
    if (!has(name)) {
      problems.push_back("missing dataset '" + name + "'");
      return std::nullopt;
    }
    H5Handle set(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.ok()) return bad(name, "cannot be opened (" + hdf5_detail() + ")");
    H5Handle type(H5Dget_type(set), H5Tclose);
    const bool same_sign = cls != H5T_INTEGER || H5Tget_sign(type) == H5Tget_sign(mem_type);
    if (H5Tget_class(type) != cls || H5Tget_size(type) != sizeof(T) || !same_sign)
      return bad(name, "has the wrong element type");
    H5Handle space(H5Dget_space(set), H5Sclose);
    if (H5Sget_simple_extent_ndims(space) != rank)
      return bad(name, "has rank " + std::to_string(H5Sget_simple_extent_ndims(space)) +
                           ", expected " + std::to_string(rank));
    std::vector<hsize_t> dims(static_cast<size_t>(rank));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    // Sizes checked before anything is allocated: no product that overflows, nothing beyond
    // the limits, nothing that the bytes the file stores cannot hold.
    hsize_t total = 1;
    for (hsize_t d : dims) {
      if (d != 0 && total > kMaxDatasetBytes / sizeof(T) / d)
        return bad(name, "is implausibly large");
      total *= d;
    }
    const hsize_t stored = H5Dget_storage_size(set);
    if (stored > file_bytes_)
      return bad(name, "stores " + std::to_string(stored) + " bytes, more than the file's " +
                           std::to_string(file_bytes_));
    if (total * sizeof(T) > kSmallDatasetBytes && total * sizeof(T) > stored * kMaxInflation)
      return bad(name, "claims " + std::to_string(total * sizeof(T)) + " bytes, more than its " +
                           std::to_string(stored) + " stored bytes can hold");
    out.resize(size_t(total));
    if (total > 0 && H5Dread(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
      return bad(name, "cannot be read (" + hdf5_detail() + ")");
    return dims;
  }

  // A 1-D dataset whose length must be `n`.
  template <class T>
  void vector1(const std::string& name, hid_t mem_type, H5T_class_t cls, size_t n,
               std::vector<T>& out) {
    auto dims = read(name, mem_type, cls, 1, out);
    if (dims && (*dims)[0] != n)
      problems.push_back("dataset '" + name + "' has " + std::to_string((*dims)[0]) +
                         " entries, expected " + std::to_string(n));
  }

  bool has_attribute(const char* name) const { return H5Aexists(file_, name) > 0; }

  template <class T>
  T attribute(const char* name, hid_t mem_type, H5T_class_t cls, T fallback) {
    if (!has_attribute(name)) {
      problems.push_back(std::string("missing attribute '") + name + "'");
      return fallback;
    }
    H5Handle attr(H5Aopen(file_, name, H5P_DEFAULT), H5Aclose);
    H5Handle type(H5Aget_type(attr), H5Tclose);
    H5Handle space(H5Aget_space(attr), H5Sclose);
    T value = fallback;
    if (!attr.ok() || H5Tget_class(type) != cls || H5Sget_simple_extent_npoints(space) != 1 ||
        H5Aread(attr, mem_type, &value) < 0) {
      H5Eclear2(H5E_DEFAULT);
      problems.push_back(std::string("attribute '") + name + "' is not a scalar of the right type");
      return fallback;
    }
    return value;
  }

  std::string string_attribute(const char* name) {
    if (!has_attribute(name)) {
      problems.push_back(std::string("missing attribute '") + name + "'");
      return {};
    }
    H5Handle attr(H5Aopen(file_, name, H5P_DEFAULT), H5Aclose);
    H5Handle type(H5Aget_type(attr), H5Tclose);
    H5Handle space(H5Aget_space(attr), H5Sclose);
    // One string, of a sane length: H5Aread writes every element of the attribute into the
    // one buffer given, so an array of strings would overrun it.
    if (!attr.ok() || H5Tget_class(type) != H5T_STRING ||
        H5Sget_simple_extent_npoints(space) != 1 ||
        (H5Tis_variable_str(type) <= 0 && H5Tget_size(type) > kMaxStringBytes)) {
      H5Eclear2(H5E_DEFAULT);
      problems.push_back(std::string("attribute '") + name + "' is not a string");
      return {};
    }
    H5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_cset(mem, H5Tget_cset(type));  // HDF5 does not convert between ASCII and UTF-8
    std::string value;
    herr_t status = -1;
    if (H5Tis_variable_str(type) > 0) {
      H5Tset_size(mem, H5T_VARIABLE);
      char* p = nullptr;
      status = H5Aread(attr, mem, &p);
      if (status >= 0 && p) {
        value.assign(p, strnlen(p, kMaxStringBytes + 1));
        H5free_memory(p);
        if (value.size() > kMaxStringBytes) status = -1;
      }
    } else {
      const size_t size = H5Tget_size(type);
      H5Tset_size(mem, size + 1);
      std::string buffer(size + 1, '\0');
      status = H5Aread(attr, mem, buffer.data());
      value = buffer.c_str();
    }
    if (status < 0) {
      H5Eclear2(H5E_DEFAULT);
      problems.push_back(std::string("attribute '") + name + "' cannot be read");
    }
    return value;
  }

  // Throws all problems collected so far, if any.
  void throw_if_problems() const {
    if (problems.empty()) return;
    Problems p;
    p.add_all(problems);
    throw Error(path_, "not a valid alvinn episode file: " + p.message());
  }

 private:
  std::nullopt_t bad(const std::string& name, const std::string& what) {
    problems.push_back("dataset '" + name + "' " + what);
    return std::nullopt;
  }

  hid_t file_;
  std::string path_;
  std::uintmax_t file_bytes_;
};

// Opens `path` read-only after checking that it is an HDF5 file of our format and
// version. Throws for anything else (these are not collected: nothing else makes sense).
H5Handle open_episode(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string(), "no such file");
  if (!fs::is_regular_file(path, ec)) throw Error(path.string(), "not a regular file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Error(path.string(), "not an HDF5 file (or its header is corrupt)");
  }
  // Before libhdf5 sees it: a corrupt global heap makes libhdf5 1.10 loop forever.
  if (auto problem = global_heap_problem_in_file(path.string()))
    throw Error(path.string(), "corrupt HDF5 file (" + *problem + ")");
  H5Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok())
    throw Error(path.string(), "corrupt or truncated HDF5 file (" + hdf5_detail() + ")");
  return file;
}

void check_format(Reader& r, const fs::path& path) {
  if (!r.has_attribute("format"))
    throw Error(path.string(),
                "not an alvinn episode file (an HDF5 file without the 'format' attribute)");
  const std::string format = r.string_attribute("format");
  if (format != kEpisodeFormatName)
    throw Error(path.string(), "not an alvinn episode file (format is '" + format + "', not '" +
                                   kEpisodeFormatName + "')");
  const int32_t version = r.attribute<int32_t>("format_version", H5T_NATIVE_INT32, H5T_INTEGER, -1);
  r.throw_if_problems();
  if (version != kEpisodeFormatVersion)
    throw Error(path.string(), "episode format version " + std::to_string(version) +
                                   ", this program reads version " +
                                   std::to_string(kEpisodeFormatVersion));
}

void read_attributes(Reader& r, EpisodeHeader& h, Episode* e) {
  h.scenario = r.string_attribute("scenario");
  h.seed = r.attribute<uint64_t>("seed", H5T_NATIVE_UINT64, H5T_INTEGER, 0);
  h.dagger_iteration = r.attribute<int32_t>("dagger_iteration", H5T_NATIVE_INT32, H5T_INTEGER, 0);
  h.beta = r.attribute<double>("beta", H5T_NATIVE_DOUBLE, H5T_FLOAT, 1.0);
  const BinLayout defaults;
  h.bins.count = r.attribute<int32_t>("bins_n", H5T_NATIVE_INT32, H5T_INTEGER, defaults.count);
  h.bins.kappa_max_per_m = static_cast<float>(r.attribute<double>(
      "bins_kappa_max_per_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, defaults.kappa_max_per_m));
  h.bins.sigma_bins = static_cast<float>(
      r.attribute<double>("bins_sigma_bins", H5T_NATIVE_DOUBLE, H5T_FLOAT, defaults.sigma_bins));
  // Written only for warped bins: absent means uniform.
  if (r.has_attribute("bins_warp_knee_per_m")) {
    h.bins.warp_knee_per_m = static_cast<float>(r.attribute<double>(
        "bins_warp_knee_per_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, defaults.warp_knee_per_m));
  }
  h.control_rate_hz = r.attribute<double>("control_rate_hz", H5T_NATIVE_DOUBLE, H5T_FLOAT, 10.0);
  if (r.has_attribute("plan")) h.plan = r.string_attribute("plan");
  if (e) {
    e->camera_json = r.string_attribute("camera_json");
    e->program_version = r.string_attribute("program_version");
    if (r.has_attribute("driver")) e->driver = r.string_attribute("driver");
  }
}

size_t step_count(Reader& r) {
  std::vector<double> time;
  auto dims = r.read("time_s", H5T_NATIVE_DOUBLE, H5T_FLOAT, 1, time);
  return dims ? size_t((*dims)[0]) : 0;
}

void read_contents(Reader& r, Episode& e) {
  const size_t n = step_count(r);
  r.vector1("time_s", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.time_s);
  auto fd = r.read("frames", H5T_NATIVE_UINT8, H5T_INTEGER, 4, e.frames);
  if (fd) {
    if ((*fd)[0] != n)
      r.problems.push_back("dataset 'frames' has " + std::to_string((*fd)[0]) +
                           " frames, expected " + std::to_string(n));
    e.rows = int((*fd)[1]);
    e.cols = int((*fd)[2]);
    e.channels = int((*fd)[3]);
  }
  r.vector1("expert_curvature_per_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.expert_curvature_per_m);
  r.vector1("expert_bin", H5T_NATIVE_INT32, H5T_INTEGER, n, e.expert_bin);
  r.vector1("driver_curvature_per_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.driver_curvature_per_m);
  r.vector1("driver_is_expert", H5T_NATIVE_UINT8, H5T_INTEGER, n, e.driver_is_expert);
  if (r.has("driver_output")) {
    auto d = r.read("driver_output", H5T_NATIVE_FLOAT, H5T_FLOAT, 2, e.driver_output);
    if (d && ((*d)[0] != n || (*d)[1] != hsize_t(e.bins.count)))
      r.problems.push_back("dataset 'driver_output' is not steps x bins_n");
  }
  r.vector1("pose_x_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.x_m);
  r.vector1("pose_y_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.y_m);
  r.vector1("pose_heading_rad", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.heading_rad);
  r.vector1("pose_speed_mps", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.speed_mps);
  r.vector1("lateral_offset_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.lateral_offset_m);
  r.vector1("heading_error_rad", H5T_NATIVE_DOUBLE, H5T_FLOAT, n, e.heading_error_rad);
  r.vector1("intervention", H5T_NATIVE_UINT8, H5T_INTEGER, n, e.intervention);
  if (r.has("infractions")) r.vector1("infractions", H5T_NATIVE_UINT8, H5T_INTEGER, n, e.infractions);
  if (r.has("commands")) r.vector1("commands", H5T_NATIVE_UINT8, H5T_INTEGER, n, e.commands);

  if (r.has("recovery")) {
    auto& rv = e.recovery;
    std::vector<double> curv;
    auto d = r.read("recovery/expert_curvature_per_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, 1, curv);
    const size_t m = d ? size_t((*d)[0]) : 0;
    rv.expert_curvature_per_m = std::move(curv);
    auto rf = r.read("recovery/frames", H5T_NATIVE_UINT8, H5T_INTEGER, 4, rv.frames);
    if (rf && ((*rf)[0] != m || (*rf)[1] != hsize_t(e.rows) || (*rf)[2] != hsize_t(e.cols) ||
               (*rf)[3] != hsize_t(e.channels)))
      r.problems.push_back("dataset 'recovery/frames' does not match the views or frame shape");
    r.vector1("recovery/expert_bin", H5T_NATIVE_INT32, H5T_INTEGER, m, rv.expert_bin);
    r.vector1("recovery/shift_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, m, rv.shift_m);
    r.vector1("recovery/yaw_rad", H5T_NATIVE_DOUBLE, H5T_FLOAT, m, rv.yaw_rad);
    r.vector1("recovery/source_step", H5T_NATIVE_INT32, H5T_INTEGER, m, rv.source_step);
  }
  if (r.has("map")) {
    auto d = r.read("map/points_xy_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, 2, e.map.points_xy_m);
    if (d && (*d)[1] != 2) r.problems.push_back("dataset 'map/points_xy_m' is not P x 2");
    r.read("map/lane_offsets", H5T_NATIVE_INT32, H5T_INTEGER, 1, e.map.lane_offsets);
    r.read("map/lane_widths_m", H5T_NATIVE_DOUBLE, H5T_FLOAT, 1, e.map.lane_widths_m);
  }
  if (r.has("traffic")) {
    r.vector1("traffic/offsets", H5T_NATIVE_INT32, H5T_INTEGER, n + 1, e.traffic.offsets);
    auto d = r.read("traffic/boxes", H5T_NATIVE_DOUBLE, H5T_FLOAT, 2, e.traffic.boxes);
    if (d && (*d)[1] != 5) r.problems.push_back("dataset 'traffic/boxes' is not T x 5");
  }
}

}  // namespace

void write_episode_file(const fs::path& path, const Episode& episode) {
  const auto problems = episode.problems();
  if (!problems.empty()) {
    Problems p;
    p.add_all(problems);
    throw Error(path.string(), "refusing to write an inconsistent episode: " + p.message());
  }
  write_hdf5_file_atomically(path, [&](H5Writer& w) { write_contents(w, episode); });
}

Episode read_episode_file(const fs::path& path) {
  std::lock_guard lock(hdf5_mutex());
  quiet_hdf5();
  H5Handle file = open_episode(path);
  std::error_code size_error;
  Reader r(file, path.string(), fs::file_size(path, size_error));
  check_format(r, path);
  Episode e;
  EpisodeHeader h;
  read_attributes(r, h, &e);
  e.scenario = h.scenario;
  e.seed = h.seed;
  e.dagger_iteration = h.dagger_iteration;
  e.beta = h.beta;
  e.bins = h.bins;
  e.control_rate_hz = h.control_rate_hz;
  e.plan = h.plan;
  read_contents(r, e);
  r.throw_if_problems();
  r.problems = e.problems();
  r.throw_if_problems();
  return e;
}

EpisodeHeader read_episode_header(const fs::path& path) {
  std::lock_guard lock(hdf5_mutex());
  quiet_hdf5();
  H5Handle file = open_episode(path);
  std::error_code size_error;
  Reader r(file, path.string(), fs::file_size(path, size_error));
  check_format(r, path);
  EpisodeHeader h;
  read_attributes(r, h, nullptr);
  h.steps = step_count(r);
  r.throw_if_problems();
  return h;
}

}  // namespace alvinn::datasets
