#pragma once
// The wire format between the Python module (_alvinn) and its worker processes
// (alvinn-py-worker): each message, either way, is
//   u64 header length H, u64 payload length P (little-endian, this machine's order),
//   H bytes of JSON text (the request or the reply), P bytes of payload (raw arrays).
// A reply's header is {"ok": true, ...} or {"error": "MESSAGE"}; arrays in the payload are
// described in the header as "arrays": [{"name", "dtype", "shape", "offset"}] (offsets in
// bytes into the payload). The worker reads on fd 3 and writes on fd 4; its stdout and
// stderr are the Python process's own (progress of training, SUMO's warnings).
// Header-only and free of the project's libraries: the module links none of them.

#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <string>

namespace alvinn::python {

// The worker's file descriptors for requests and replies.
inline constexpr int kRequestFd = 3;
inline constexpr int kReplyFd = 4;
// Largest header or payload accepted [bytes] (a million 30x32 frames is ~1 GB).
inline constexpr std::uint64_t kMaxPart = std::uint64_t{4} << 30;

// Writes all `n` bytes; false when the other side is gone.
inline bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

// Reads exactly `n` bytes; false at end of file or on an error.
inline bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t k = ::read(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

// One message: false when the other side is gone.
inline bool send_message(int fd, const std::string& header, const std::string& payload) {
  const std::uint64_t sizes[2] = {header.size(), payload.size()};
  return write_all(fd, sizes, sizeof sizes) && write_all(fd, header.data(), header.size()) &&
         write_all(fd, payload.data(), payload.size());
}

// One message into `header` and `payload`: false at end of file, on an error or for a part
// larger than kMaxPart.
inline bool receive_message(int fd, std::string& header, std::string& payload) {
  std::uint64_t sizes[2];
  if (!read_all(fd, sizes, sizeof sizes) || sizes[0] > kMaxPart || sizes[1] > kMaxPart)
    return false;
  header.resize(sizes[0]);
  payload.resize(sizes[1]);
  return read_all(fd, header.data(), header.size()) && read_all(fd, payload.data(), payload.size());
}

}  // namespace alvinn::python
