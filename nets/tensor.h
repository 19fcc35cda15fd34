#pragma once
// Tensor: the one data container of the nets library.
//
// Layout (written once, here): a tensor is a batch of N samples, each C channels of
// H rows × W columns, stored NCHW row-major in one contiguous float32 buffer:
//   element (n, c, h, w) is at  ((n·C + c)·H + h)·W + w.
// Row 0 is the top of an image. Dense activations are N×C×1×1. The buffer is 64-byte
// aligned (one AVX-512 register / cache line) and owned by the tensor. One exception, inside
// a network: the activations (and their gradients) between two convolutions may hold the
// same elements pixel-major, (n, h, w, c) at ((n·H + h)·W + w)·C + c (see
// nets::Workspace::layout); the shape still reads C, H, W.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace alvinn::nets {

// Shape of one sample: channels × height × width (all ≥ 1 for a valid shape).
struct SampleShape {
  int c = 0;
  int h = 0;
  int w = 0;
  // Number of floats in one sample.
  int size() const { return c * h * w; }
  bool operator==(const SampleShape&) const = default;
  // "CxHxW", for messages.
  std::string str() const;
};

// A batch of n samples of one SampleShape, NCHW, owning a 64-byte aligned buffer.
// The buffer is allocated for a capacity of samples; set_batch() changes n within that
// capacity without allocating (so a workspace sized once serves smaller last batches).
class Tensor {
 public:
  Tensor() = default;
  // Allocates room for capacity samples of shape s, zero-filled, with n = capacity.
  Tensor(int capacity, SampleShape s);
  Tensor(const Tensor& other);
  Tensor& operator=(const Tensor& other);
  Tensor(Tensor&&) noexcept = default;
  Tensor& operator=(Tensor&&) noexcept = default;

  // Re-allocates for capacity samples of shape s (zero-filled); n = capacity.
  void reset(int capacity, SampleShape s);
  // Sets the current batch size; 0 ≤ n ≤ capacity (checked). Never allocates.
  void set_batch(int n);

  int n() const { return n_; }
  int capacity() const { return capacity_; }
  SampleShape shape() const { return shape_; }
  int c() const { return shape_.c; }
  int h() const { return shape_.h; }
  int w() const { return shape_.w; }
  // Floats per sample, and floats in the current batch (n · per-sample).
  int sample_size() const { return shape_.size(); }
  std::size_t size() const { return static_cast<std::size_t>(n_) * shape_.size(); }

  float* data() { return data_.get(); }
  const float* data() const { return data_.get(); }
  // Pointer to the first float of sample i (0 ≤ i < capacity).
  float* sample(int i) { return data_.get() + static_cast<std::size_t>(i) * shape_.size(); }
  const float* sample(int i) const {
    return data_.get() + static_cast<std::size_t>(i) * shape_.size();
  }
  // Element (n, c, h, w); bounds are the caller's business (use in tests and set-up).
  float& at(int n, int c, int h, int w) {
    return data_
        .get()[((static_cast<std::size_t>(n) * shape_.c + c) * shape_.h + h) * shape_.w + w];
  }
  float at(int n, int c, int h, int w) const {
    return data_
        .get()[((static_cast<std::size_t>(n) * shape_.c + c) * shape_.h + h) * shape_.w + w];
  }
  // The current batch as a span (n · per-sample floats).
  std::span<float> span() { return {data(), size()}; }
  std::span<const float> span() const { return {data(), size()}; }
  // Sets every float of the whole capacity to v.
  void fill(float v);

 private:
  struct FreeDeleter {
    void operator()(float* p) const;
  };
  std::unique_ptr<float[], FreeDeleter> data_;
  SampleShape shape_{};
  int capacity_ = 0;
  int n_ = 0;
};

// A float buffer of fixed size, 64-byte aligned, zero-filled; for scratch (im2col columns).
class AlignedBuffer {
 public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t floats) { resize(floats); }
  // Re-allocates to exactly floats (zero-filled) unless it already has that size.
  void resize(std::size_t floats);
  float* data() { return data_.get(); }
  const float* data() const { return data_.get(); }
  std::size_t size() const { return size_; }

 private:
  struct FreeDeleter {
    void operator()(float* p) const;
  };
  std::unique_ptr<float[], FreeDeleter> data_;
  std::size_t size_ = 0;
};

// Allocates floats zero-filled floats aligned to 64 bytes (never null for floats > 0;
// throws std::bad_alloc when memory is exhausted). Free with std::free.
float* aligned_floats(std::size_t floats);

}  // namespace alvinn::nets
