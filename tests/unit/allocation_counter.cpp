// The replacement allocation functions behind allocation_counter.hpp. Exactly one translation
// unit of the test binary may define them: this one.
#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define AMBD_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define AMBD_COUNT_MALLOC 0
#endif
#endif
#if !defined(AMBD_COUNT_MALLOC)
#if defined(__GLIBC__)
#define AMBD_COUNT_MALLOC 1
#else
#define AMBD_COUNT_MALLOC 0
#endif
#endif

namespace {

constinit std::atomic<std::size_t> g_allocations{0};
constinit std::atomic<std::size_t> g_deallocations{0};

void count_allocation() noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
void count_deallocation() noexcept {
  g_deallocations.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

#if AMBD_COUNT_MALLOC
// glibc's allocator under its internal names: what the replacements below forward to.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);
}

namespace {
void* raw_malloc(std::size_t size) noexcept {
  return __libc_malloc(size);
}
void* raw_aligned(std::size_t alignment, std::size_t size) noexcept {
  return __libc_memalign(alignment, size);
}
void raw_free(void* pointer) noexcept {
  __libc_free(pointer);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) noexcept {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  count_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  count_allocation();
  return __libc_realloc(pointer, size);
}
void free(void* pointer) noexcept {
  if (pointer != nullptr) count_deallocation();
  __libc_free(pointer);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  count_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr && size != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#else
namespace {
void* raw_malloc(std::size_t size) noexcept {
  return std::malloc(size);
}
void* raw_aligned(std::size_t alignment, std::size_t size) noexcept {
  return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
}
void raw_free(void* pointer) noexcept {
  std::free(pointer);
}
}  // namespace
#endif

namespace ambd::test {

std::size_t allocations() noexcept {
  return g_allocations.load(std::memory_order_relaxed);
}
std::size_t deallocations() noexcept {
  return g_deallocations.load(std::memory_order_relaxed);
}
bool counts_malloc() noexcept {
  return AMBD_COUNT_MALLOC != 0;
}

}  // namespace ambd::test

namespace {

void* allocate(std::size_t size, std::size_t alignment) {
  if (size == 0) size = 1;
  for (;;) {
    void* p = alignment <= __STDCPP_DEFAULT_NEW_ALIGNMENT__ ? raw_malloc(size)
                                                            : raw_aligned(alignment, size);
    if (p != nullptr) {
      count_allocation();
      return p;
    }
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* allocate_nothrow(std::size_t size, std::size_t alignment) noexcept {
  try {
    return allocate(size, alignment);
  } catch (...) {
    return nullptr;
  }
}

void release(void* pointer) noexcept {
  if (pointer == nullptr) return;
  count_deallocation();
  raw_free(pointer);
}

constexpr std::size_t kDefault = 0;
std::size_t to_size(std::align_val_t alignment) {
  return static_cast<std::size_t>(alignment);
}

}  // namespace

void* operator new(std::size_t size) {
  return allocate(size, kDefault);
}
void* operator new[](std::size_t size) {
  return allocate(size, kDefault);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, kDefault);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, kDefault);
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return allocate(size, to_size(alignment));
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return allocate(size, to_size(alignment));
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, to_size(alignment));
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return allocate_nothrow(size, to_size(alignment));
}

void operator delete(void* pointer) noexcept {
  release(pointer);
}
void operator delete[](void* pointer) noexcept {
  release(pointer);
}
void operator delete(void* pointer, const std::nothrow_t&) noexcept {
  release(pointer);
}
void operator delete[](void* pointer, const std::nothrow_t&) noexcept {
  release(pointer);
}
void operator delete(void* pointer, std::size_t) noexcept {
  release(pointer);
}
void operator delete[](void* pointer, std::size_t) noexcept {
  release(pointer);
}
void operator delete(void* pointer, std::align_val_t) noexcept {
  release(pointer);
}
void operator delete[](void* pointer, std::align_val_t) noexcept {
  release(pointer);
}
void operator delete(void* pointer, std::size_t, std::align_val_t) noexcept {
  release(pointer);
}
void operator delete[](void* pointer, std::size_t, std::align_val_t) noexcept {
  release(pointer);
}
void operator delete(void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  release(pointer);
}
void operator delete[](void* pointer, std::align_val_t, const std::nothrow_t&) noexcept {
  release(pointer);
}
