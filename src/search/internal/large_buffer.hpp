#pragma once
// LargeBuffer<T>: a fixed-size scratch array of trivially copyable T for the big temporary arrays of the
// search and filter kernels. Above a few MB it is mapped directly and, on Linux, marked for transparent
// huge pages (madvise MADV_HUGEPAGE), so first touching it costs one page fault per 2 MB instead of one per
// 4 KB; on virtual machines those faults were a third of the time of a 1M-point voxel downsampling.
// Contents start zeroed when mapped, uninitialized otherwise (callers write before they read).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace rpk::internal {

template <class T>
class LargeBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "LargeBuffer holds trivially copyable items only");

 public:
  LargeBuffer() = default;
  explicit LargeBuffer(std::size_t count) { allocate(count); }
  ~LargeBuffer() { release(); }
  LargeBuffer(const LargeBuffer&) = delete;
  LargeBuffer& operator=(const LargeBuffer&) = delete;
  LargeBuffer(LargeBuffer&& o) noexcept { swap(o); }
  LargeBuffer& operator=(LargeBuffer&& o) noexcept {
    if (this != &o) {
      release();
      swap(o);
    }
    return *this;
  }

  T* data() { return data_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  /// Frees the memory now (instead of at destruction).
  void reset() { release(); }

 private:
  static constexpr std::size_t kHugePage = std::size_t(2) << 20;
  static constexpr std::size_t kMapThreshold = std::size_t(4) << 20;  // smaller buffers come from malloc

  void allocate(std::size_t count) {
    size_ = count;
    if (count == 0) return;
    const std::size_t bytes = count * sizeof(T);
#if defined(__linux__)
    if (bytes >= kMapThreshold) {
      const std::size_t rounded = (bytes + kHugePage - 1) & ~(kHugePage - 1);
      map_bytes_ = rounded + kHugePage;  // room to start at a 2 MB boundary
      void* p = mmap(nullptr, map_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      map_ = p;
      const std::uintptr_t aligned = (reinterpret_cast<std::uintptr_t>(p) + kHugePage - 1) & ~(kHugePage - 1);
#if defined(MADV_HUGEPAGE)
      madvise(reinterpret_cast<void*>(aligned), rounded, MADV_HUGEPAGE);  // only a hint: failure is harmless
#endif
      data_ = reinterpret_cast<T*>(aligned);
      return;
    }
#endif
    data_ = static_cast<T*>(std::malloc(bytes));
    if (data_ == nullptr) throw std::bad_alloc();
  }
  void release() {  // frees the memory and leaves the buffer empty
#if defined(__linux__)
    if (map_ != nullptr) munmap(map_, map_bytes_);
    else std::free(data_);
#else
    std::free(data_);
#endif
    data_ = nullptr;
    size_ = 0;
    map_ = nullptr;
    map_bytes_ = 0;
  }
  void swap(LargeBuffer& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    std::swap(map_, o.map_);
    std::swap(map_bytes_, o.map_bytes_);
  }

  T* data_ = nullptr;
  std::size_t size_ = 0;
  void* map_ = nullptr;
  std::size_t map_bytes_ = 0;
};

}  // namespace rpk::internal
