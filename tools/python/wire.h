#pragma once
// The wire format between the Python module (_alvinn) and its worker processes
// (alvinn-py-worker): each message, either way, is
//   u64 header length H, u64 payload length P (little-endian, this machine's order),
//   H bytes of header, P bytes of payload,
// written with one writev (one wake-up of the reader, not one per part) and read through a
// MessageReader (usually one read per message).
//
// Headers are JSON text (the request or the reply), except for the per-step messages of an
// environment, which have a fixed binary layout because they are the hot path (issue 17:
// Env.step within 15 % of the command line's closed loop):
//   request  header "step", payload one double: the curvature [1/m];
//   reply    header "obs",  payload an ObservationRecord, the frame's pixels (rows × cols ×
//            channels bytes) and `extra_json_bytes` of JSON text: an object merged into the
//            step's info (the episode's metrics at the end; empty before).
// The reply to "reset" is an "obs" message too. A JSON reply is {"ok": true, ...} or
// {"error": "MESSAGE"} (also the reply to a failed "step"); arrays in its payload are
// described in the header as "arrays": [{"name", "dtype", "shape", "offset"}] (offsets in
// bytes into the payload). The worker reads on fd 3 and writes on fd 4; its stdout and
// stderr are the Python process's own (progress of training, SUMO's warnings).
// Header-only and free of the project's libraries: the module links none of them.

#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

namespace alvinn::python {

// The worker's file descriptors for requests and replies.
inline constexpr int kRequestFd = 3;
inline constexpr int kReplyFd = 4;
// Largest header or payload accepted [bytes] (a million 30x32 frames is ~1 GB).
inline constexpr std::uint64_t kMaxPart = std::uint64_t{4} << 30;

// The binary headers of the step path (no JSON text starts with a letter other than t/f/n).
inline constexpr std::string_view kStepHeader = "step";
inline constexpr std::string_view kObservationHeader = "obs";

// What an "obs" reply's payload starts with: one observation and, after a step, what the
// step did. Python reads it with struct format "<11dq3iI5B3x" (tools/python/alvinn/env.py):
// keep the two in step.
struct ObservationRecord {
  enum Kind : std::uint8_t {
    kReset = 0,  // the first observation of an episode (no step fields)
    kStep = 1,   // after a step: the step's fields and the new observation
    kEnd = 2,    // the step that ended the episode: the step's fields only; the frame is the
                 // last observation again and the extra JSON holds "episode"
  };
  double distance_m = 0;               // step: metres driven in it
  double judged_lateral_offset_m = 0;  // step: the offset the step was judged at
  double expert_curvature_per_m = 0;   // observation: the expert's label [1/m]
  double lateral_offset_m = 0;
  double heading_error_rad = 0;
  double time_s = 0;
  double speed_mps = 0;
  double pose_x_m = 0, pose_y_m = 0, pose_heading_rad = 0, pose_speed_mps = 0;
  std::int64_t step = 0;
  std::int32_t rows = 0, cols = 0, channels = 0;
  std::uint32_t extra_json_bytes = 0;
  std::uint8_t kind = kReset;
  std::uint8_t intervention = 0, collision = 0, lane_departure = 0;
  std::uint8_t command = 0;  // observation: the route command (drive/world/route_commands.h)
  std::uint8_t unused[3] = {};
};
static_assert(std::is_trivially_copyable_v<ObservationRecord> &&
                  std::is_standard_layout_v<ObservationRecord> && sizeof(ObservationRecord) == 120,
              "ObservationRecord is read by Python's struct format \"<11dq3iI5B3x\"");
static_assert(offsetof(ObservationRecord, step) == 88 && offsetof(ObservationRecord, kind) == 112);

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

// One message: false when the other side is gone. One writev for the sizes, header and
// payload (continued where a large message is written only in part).
inline bool send_message(int fd, std::string_view header, std::string_view payload) {
  const std::uint64_t sizes[2] = {header.size(), payload.size()};
  iovec parts[3] = {{const_cast<std::uint64_t*>(sizes), sizeof sizes},
                    {const_cast<char*>(header.data()), header.size()},
                    {const_cast<char*>(payload.data()), payload.size()}};
  iovec* at = parts;
  int left = 3;
  while (left > 0) {
    const ssize_t k = ::writev(fd, at, left);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    auto done = static_cast<std::size_t>(k);
    while (left > 0 && done >= at->iov_len) {
      done -= at->iov_len;
      ++at;
      --left;
    }
    if (left > 0) {
      at->iov_base = static_cast<char*>(at->iov_base) + done;
      at->iov_len -= done;
    }
  }
  return true;
}

// Reads messages from one descriptor with as few reads as the writer allows: each read asks
// for what a small message needs and more, and keeps what comes beyond the current message
// for the next.
class MessageReader {
 public:
  explicit MessageReader(int fd = -1) : fd_(fd) {}
  int fd() const { return fd_; }

  // One message into `header` and `payload`: false at end of file, on an error or for a
  // part larger than kMaxPart.
  bool receive(std::string& header, std::string& payload) {
    std::uint64_t sizes[2];
    if (!take(sizes, sizeof sizes) || sizes[0] > kMaxPart || sizes[1] > kMaxPart) return false;
    header.resize(sizes[0]);
    payload.resize(sizes[1]);
    return take(header.data(), header.size()) && take(payload.data(), payload.size());
  }

 private:
  // Copies `n` bytes out of the buffer, reading more first when it holds fewer; a part
  // larger than the buffer is read straight into `out`.
  bool take(void* out, std::size_t n) {
    char* p = static_cast<char*>(out);
    while (n > 0) {
      if (begin_ == end_) {
        begin_ = end_ = 0;
        if (n >= sizeof buffer_) return read_all(fd_, p, n);
        ssize_t k;
        do k = ::read(fd_, buffer_, sizeof buffer_);
        while (k < 0 && errno == EINTR);
        if (k <= 0) return false;
        end_ = static_cast<std::size_t>(k);
      }
      const std::size_t m = n < end_ - begin_ ? n : end_ - begin_;
      std::memcpy(p, buffer_ + begin_, m);
      begin_ += m;
      p += m;
      n -= m;
    }
    return true;
  }

  int fd_;
  char buffer_[16384];
  std::size_t begin_ = 0, end_ = 0;
};

}  // namespace alvinn::python
