#include "datasets/hdf5_global_heap.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/error.h"

namespace alvinn::datasets {
namespace {

// Little-endian unsigned integer of `width` bytes (HDF5 stores every field so).
std::uint64_t decode(const unsigned char* p, std::size_t width) {
  std::uint64_t v = 0;
  for (std::size_t i = width; i-- > 0;) v = (v << 8) | p[i];
  return v;
}

// "Size of lengths" from the superblock (HDF5 file format specification, section II.A),
// which may sit at 0, 512, 1024, ... bytes; 8 (what libhdf5 writes) when it is not found.
std::size_t length_width(std::string_view b) {
  static const char kSignature[] = "\x89HDF\r\n\x1a\n";
  for (std::size_t at = 0; at + 16 <= b.size(); at = at == 0 ? 512 : at * 2) {
    if (b.compare(at, 8, kSignature, 8) != 0) continue;
    const unsigned version = static_cast<unsigned char>(b[at + 8]);
    const std::size_t field = version <= 1 ? 14 : 10;
    const unsigned w = static_cast<unsigned char>(b[at + field]);
    return w == 2 || w == 4 || w == 8 || w == 16 ? w : 8;
  }
  return 8;
}

// Walks one collection as libhdf5's H5HG__cache_heap_deserialize does.
std::optional<std::string> collection_problem(const unsigned char* c, std::uint64_t size,
                                              std::size_t lw, std::size_t offset) {
  const std::size_t header = 8 + lw;         // "GCOL", version, 3 reserved, collection size
  const std::size_t object_header = 8 + lw;  // index, references, 4 reserved, object size
  std::uint64_t p = header;
  while (p < size) {
    if (p + object_header > size) break;  // a tail too small for an object: free space
    const unsigned index = static_cast<unsigned>(decode(c + p, 2));
    const std::uint64_t object = decode(c + p + 8, lw > 8 ? 8 : lw);
    const bool wide = lw > 8 && decode(c + p + 16, lw - 8) != 0;
    // Objects are padded to 8 bytes; index 0 is the free space, whose size counts its header.
    const std::uint64_t aligned = object > UINT64_MAX - 7 ? 0 : (object + 7) / 8 * 8;
    const std::uint64_t need = index > 0 ? object_header + aligned : object;
    if (wide || need == 0 || (index > 0 && aligned == 0 && object != 0) || need > size - p) {
      return "global heap collection at byte " + std::to_string(offset) + ": object " +
             std::to_string(index) + " at byte " + std::to_string(offset + p) + " states " +
             std::to_string(object) + " bytes, " +
             (need == 0 ? "which never moves on to the next object"
                        : "which runs past the collection's end");
    }
    p += need;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> global_heap_problem(std::string_view b) {
  const std::size_t lw = length_width(b);
  const auto* u = reinterpret_cast<const unsigned char*>(b.data());
  for (std::size_t at = b.find("GCOL"); at != std::string_view::npos; at = b.find("GCOL", at + 1)) {
    if (at + 8 + lw > b.size() || u[at + 4] != 1) continue;
    const std::uint64_t size = decode(u + at + 8, lw > 8 ? 8 : lw);
    if (size < 8 + lw || size > b.size() - at) continue;  // not a collection libhdf5 would load
    if (auto problem = collection_problem(u + at, size, lw, at)) return problem;
  }
  return std::nullopt;
}

std::optional<std::string> global_heap_problem_in_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw Error(path, std::string("cannot read: ") + std::strerror(e));
  }
  if (st.st_size == 0) {
    ::close(fd);
    return std::nullopt;
  }
  const auto n = static_cast<std::size_t>(st.st_size);
  void* map = ::mmap(nullptr, n, PROT_READ, MAP_PRIVATE, fd, 0);
  const int e = errno;
  ::close(fd);
  if (map == MAP_FAILED) throw Error(path, std::string("cannot read: ") + std::strerror(e));
  std::optional<std::string> problem;
  try {
    problem = global_heap_problem(std::string_view(static_cast<const char*>(map), n));
  } catch (...) {
    ::munmap(map, n);
    throw;
  }
  ::munmap(map, n);
  return problem;
}

}  // namespace alvinn::datasets
