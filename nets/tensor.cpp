#include "nets/tensor.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <new>

#include "common/error.h"

namespace alvinn::nets {

std::string SampleShape::str() const {
  return std::to_string(c) + "x" + std::to_string(h) + "x" + std::to_string(w);
}

float* aligned_floats(std::size_t floats) {
  if (floats == 0) return nullptr;
  // aligned_alloc wants a size that is a multiple of the alignment.
  const std::size_t bytes = (floats * sizeof(float) + 63) / 64 * 64;
  void* p = std::aligned_alloc(64, bytes);
  if (p == nullptr) throw std::bad_alloc();
  std::memset(p, 0, bytes);
  return static_cast<float*>(p);
}

void Tensor::FreeDeleter::operator()(float* p) const { std::free(p); }
void AlignedBuffer::FreeDeleter::operator()(float* p) const { std::free(p); }

Tensor::Tensor(int capacity, SampleShape s) { reset(capacity, s); }

Tensor::Tensor(const Tensor& other) { *this = other; }

Tensor& Tensor::operator=(const Tensor& other) {
  if (this == &other) return *this;
  reset(other.capacity_, other.shape_);
  n_ = other.n_;
  const std::size_t total = static_cast<std::size_t>(capacity_) * shape_.size();
  if (total > 0) std::memcpy(data_.get(), other.data_.get(), total * sizeof(float));
  return *this;
}

void Tensor::reset(int capacity, SampleShape s) {
  ALVINN_CHECK(capacity >= 0 && s.c >= 0 && s.h >= 0 && s.w >= 0);
  data_.reset(aligned_floats(static_cast<std::size_t>(capacity) * s.size()));
  shape_ = s;
  capacity_ = capacity;
  n_ = capacity;
}

void Tensor::set_batch(int n) {
  ALVINN_CHECK(n >= 0 && n <= capacity_);
  n_ = n;
}

void Tensor::fill(float v) {
  std::fill_n(data_.get(), static_cast<std::size_t>(capacity_) * shape_.size(), v);
}

void AlignedBuffer::resize(std::size_t floats) {
  if (floats == size_ && data_) return;
  data_.reset(aligned_floats(floats));
  size_ = floats;
}

}  // namespace alvinn::nets
