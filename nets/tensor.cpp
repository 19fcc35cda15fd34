#include "nets/tensor.h"

#include <sys/mman.h>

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
  // Buffers of a megabyte and more (a CNN workspace's activations and scratch at batch 64)
  // go on transparent huge pages where the kernel allows it: the layers stream them with
  // large strides, and on 4 KiB pages both the TLB misses and the cache-set placement of
  // the physical pages varied the training step by ±10 % from one process to the next.
  constexpr std::size_t kHugePage = std::size_t{2} << 20;
  const bool huge = floats * sizeof(float) >= kHugePage / 2;
  const std::size_t align = huge ? kHugePage : 64;
  // aligned_alloc wants a size that is a multiple of the alignment.
  const std::size_t bytes = (floats * sizeof(float) + align - 1) / align * align;
  void* p = std::aligned_alloc(align, bytes);
  if (p == nullptr) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
  if (huge) madvise(p, bytes, MADV_HUGEPAGE);  // advice only: failure changes nothing
#endif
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
