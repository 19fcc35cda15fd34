#include "datasets/hdf5_writer.h"

#include <algorithm>
#include <system_error>

#include "common/error.h"
#include "common/file_lock.h"
#include "common/text_file.h"

namespace alvinn::datasets {

namespace fs = std::filesystem;

std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex m;
  return m;
}

namespace {

herr_t collect_error(unsigned n, const H5E_error2_t* e, void* data) {
  auto* text = static_cast<std::string*>(data);
  if (n < 2 && e->desc && e->desc[0]) {
    if (!text->empty()) *text += " / ";
    *text += e->desc;
  }
  return 0;
}

}  // namespace

std::string hdf5_detail() {
  std::string text;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? std::string("HDF5 error") : "HDF5: " + text;
}

void quiet_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void H5Writer::group(const std::string& name) {
  H5Handle props(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  if (!props.ok() || H5Pset_obj_track_times(props, false) < 0)
    fail("cannot set properties for group " + name);
  H5Handle g(H5Gcreate2(file_, name.c_str(), H5P_DEFAULT, props, H5P_DEFAULT), H5Gclose);
  if (!g.ok()) fail("cannot create group " + name);
}

void H5Writer::dataset(const std::string& name, hid_t type, std::vector<hsize_t> dims,
                       const void* data, hsize_t chunk_rows) {
  H5Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose);
  if (!space.ok()) fail("cannot create dataspace for " + name);
  // No object modification times: the same contents always give the same bytes (hashes,
  // reproducible datasets).
  H5Handle props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!props.ok() || H5Pset_obj_track_times(props, false) < 0)
    fail("cannot set properties for " + name);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (chunk_rows > 0 && total > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = std::min<hsize_t>(chunk_rows, dims[0]);
    if (H5Pset_chunk(props, int(chunk.size()), chunk.data()) < 0 || H5Pset_shuffle(props) < 0)
      fail("cannot set chunking for " + name);
    if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0 && H5Pset_deflate(props, 4) < 0)
      fail("cannot set compression for " + name);
  }
  H5Handle set(H5Dcreate2(file_, name.c_str(), type, space, H5P_DEFAULT, props, H5P_DEFAULT),
               H5Dclose);
  if (!set.ok()) fail("cannot create dataset " + name);
  if (total > 0 && H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot write dataset " + name);
}

void H5Writer::attribute(const std::string& name, hid_t type, const void* value,
                         const std::string& object) {
  H5Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Handle attr(H5Acreate_by_name(file_, object.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                                  H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
  if (!attr.ok() || H5Awrite(attr, type, value) < 0) fail("cannot write attribute " + name);
}

void H5Writer::attribute(const std::string& name, const std::string& value,
                         const std::string& object) {
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const char* p = value.c_str();
  attribute(name, type, &p, object);
}

void H5Writer::fail(const std::string& what) const {
  throw Error(path_, what + " (" + hdf5_detail() + ")");
}

void write_hdf5_file_atomically(const fs::path& path, const std::function<void(H5Writer&)>& write) {
  const fs::path tmp = temporary_path(path);
  const FileLock owner = own_temporary(tmp, path);
  {
    std::lock_guard lock(hdf5_mutex());
    quiet_hdf5();
    try {
      H5Handle create(H5Pcreate(H5P_FILE_CREATE), H5Pclose);  // root group: no object times
      if (!create.ok() || H5Pset_obj_track_times(create, false) < 0)
        throw Error(path.string(), "cannot set file properties (" + hdf5_detail() + ")");
      H5Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, create, H5P_DEFAULT), H5Fclose);
      if (!file.ok())
        throw Error(path.string(), "cannot create " + tmp.string() + " (" + hdf5_detail() + ")");
      H5Writer w(file, path.string());
      write(w);
      if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) w.fail("cannot flush");
    } catch (...) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw;
    }
  }
  commit_temporary(tmp, path);
}

}  // namespace alvinn::datasets
