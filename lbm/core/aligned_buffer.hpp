/// \brief Page-aligned, first-touch-initialised storage for large fields.
///
/// Fields are allocated 2 MiB aligned and advised for transparent huge pages (4 KiB pages cost
/// 1.5-1.8x in the pull kernels on this machine, see docs/performance.md), and they are first
/// touched by the same OpenMP static schedule that the kernels use, so that pages land near the
/// threads that use them.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <utility>

namespace lbm {

template <class T>
class AlignedBuffer {
 public:
  static constexpr std::size_t alignment = std::size_t(2) << 20;

  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t n, T value = T{}) { allocate(n, value); }
  AlignedBuffer(const AlignedBuffer& other) {
    allocate(other.size_, T{});
    std::memcpy(data_, other.data_, size_ * sizeof(T));
  }
  AlignedBuffer& operator=(const AlignedBuffer& other) {
    if (this != &other) {
      AlignedBuffer tmp(other);
      swap(tmp);
    }
    return *this;
  }
  AlignedBuffer(AlignedBuffer&& other) noexcept { swap(other); }
  AlignedBuffer& operator=(AlignedBuffer&& other) noexcept {
    swap(other);
    return *this;
  }
  ~AlignedBuffer() { std::free(data_); }

  void swap(AlignedBuffer& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  std::size_t bytes() const { return size_ * sizeof(T); }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  void allocate(std::size_t n, T value) {
    size_ = n;
    if (n == 0) return;
    const std::size_t bytes = ((n * sizeof(T) + alignment - 1) / alignment) * alignment;
    data_ = static_cast<T*>(std::aligned_alloc(alignment, bytes));
    if (!data_) throw std::bad_alloc();
    madvise(data_, bytes, MADV_HUGEPAGE);
    const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < count; ++i) data_[i] = value;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace lbm
