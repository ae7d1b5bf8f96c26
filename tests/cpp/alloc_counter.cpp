#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SEAIC_NO_MALLOC_HOOK 1
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define SEAIC_NO_MALLOC_HOOK 1
#endif
#endif

namespace {
std::atomic<std::size_t> g_allocations{0};
thread_local std::size_t t_allocations = 0;  // static TLS of the executable: safe inside malloc
inline void count_one() {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
}
}  // namespace

#if !defined(SEAIC_NO_MALLOC_HOOK) && defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) {
  count_one();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  count_one();
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  count_one();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  count_one();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count_one();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  count_one();
  void* p = __libc_memalign(a, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
namespace seaic_test {
bool allocation_counting_available() {
  // Prove the hook is live: one real allocation must be seen.
  const std::size_t before = g_allocations.load();
  void* volatile p = std::malloc(32);
  std::free(p);
  return g_allocations.load() > before;
}
}  // namespace seaic_test
#else
namespace seaic_test {
bool allocation_counting_available() {
  return false;
}
}  // namespace seaic_test
#endif

namespace seaic_test {
AllocationCounter::AllocationCounter() : start_(g_allocations.load()), thread_start_(t_allocations) {}
AllocationCounter::~AllocationCounter() = default;
std::size_t AllocationCounter::count() const {
  return g_allocations.load() - start_;
}
std::size_t AllocationCounter::count_this_thread() const {
  return t_allocations - thread_start_;
}
}  // namespace seaic_test
