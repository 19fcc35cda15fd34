#pragma once
// What the files of datasets/ that write HDF5 share (episode files, Minari exports): one
// mutex for every libhdf5 call of the process, a move-only handle, libhdf5's error stack as
// text, and a writer of groups, datasets and attributes that names the target file in its
// errors. Internal to datasets/: nothing outside it includes HDF5.

#include <hdf5.h>

#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace alvinn::datasets {

// The Debian HDF5 build is not thread-safe: every call from datasets/ holds this mutex.
// Recursive, so that an export may read episode files while its own file is open.
std::recursive_mutex& hdf5_mutex();

// One HDF5 handle with its close function (move-only).
class H5Handle {
 public:
  H5Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  H5Handle(H5Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  ~H5Handle() {
    if (id_ >= 0) close_(id_);
  }
  bool ok() const { return id_ >= 0; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// The innermost messages of HDF5's error stack ("HDF5: ..."), which is then cleared.
std::string hdf5_detail();
// Turns off libhdf5's own printing of errors (they become alvinn::Error messages).
void quiet_hdf5();

// Writes groups, datasets and attributes into one open file; names are paths from the root
// ("recovery/frames"). No object modification times are stored, so the same contents always
// give the same bytes. Every failure throws alvinn::Error(path, what + HDF5's detail).
class H5Writer {
 public:
  H5Writer(hid_t file, std::string path) : file_(file), path_(std::move(path)) {}

  void group(const std::string& name);
  // A dataset of `dims` from `data` (memory type = file type). `chunk_rows` > 0 chunks along
  // the first axis and compresses with shuffle + gzip.
  void dataset(const std::string& name, hid_t type, std::vector<hsize_t> dims, const void* data,
               hsize_t chunk_rows = 0);
  template <class T>
  void vector1(const std::string& name, hid_t type, const std::vector<T>& v) {
    dataset(name, type, {hsize_t(v.size())}, v.data());
  }
  // A scalar attribute of the object `object` ("." = the root group).
  void attribute(const std::string& name, hid_t type, const void* value,
                 const std::string& object = ".");
  // A variable-length UTF-8 string attribute.
  void attribute(const std::string& name, const std::string& value,
                 const std::string& object = ".");

  [[noreturn]] void fail(const std::string& what) const;

 private:
  hid_t file_;
  std::string path_;
};

// Writes a new HDF5 file at `path` atomically (common/text_file.h: into its temporary,
// flushed, renamed over `path`), its contents made by `write`; holds hdf5_mutex() meanwhile.
// Throws alvinn::Error(path, problem); the temporary is removed on failure.
void write_hdf5_file_atomically(const std::filesystem::path& path,
                                const std::function<void(H5Writer&)>& write);

}  // namespace alvinn::datasets
