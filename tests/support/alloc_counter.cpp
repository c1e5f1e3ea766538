// Replacement of the global allocation functions for the test binary (see the header).
#include "tests/support/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define GENDP_COUNT_MALLOC 0
#else
#define GENDP_COUNT_MALLOC 1
#endif

namespace {
std::atomic<std::uint64_t> g_allocations{0};
inline void count() {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace gendp::test {
std::uint64_t total_allocations() {
  return g_allocations.load(std::memory_order_relaxed);
}
bool counts_malloc() {
  return GENDP_COUNT_MALLOC != 0;
}
}  // namespace gendp::test

#if GENDP_COUNT_MALLOC
// glibc's own entry points, so the replacements below can forward without recursion.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  count();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) {
  __libc_free(p);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count();
  return __libc_memalign(a, n);
}
void* memalign(std::size_t a, std::size_t n) {
  count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  count();
  void* p = __libc_memalign(a, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
namespace {
void* raw_alloc(std::size_t n) {
  return __libc_malloc(n ? n : 1);
}
void* raw_alloc_aligned(std::size_t n, std::size_t a) {
  return __libc_memalign(a, n ? n : 1);
}
void raw_free(void* p) {
  __libc_free(p);
}
}  // namespace
#else
namespace {
void* raw_alloc(std::size_t n) {
  return std::malloc(n ? n : 1);
}
void* raw_alloc_aligned(std::size_t n, std::size_t a) {
  return std::aligned_alloc(a, (n + a - 1) / a * a);
}
void raw_free(void* p) {
  std::free(p);
}
}  // namespace
#endif

namespace {
void* counted_new(std::size_t n) {
  count();
  void* p = raw_alloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* counted_new_aligned(std::size_t n, std::align_val_t a) {
  count();
  void* p = raw_alloc_aligned(n, static_cast<std::size_t>(a));
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) {
  return counted_new(n);
}
void* operator new[](std::size_t n) {
  return counted_new(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_new_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_new_aligned(n, a);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  count();
  return raw_alloc(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  count();
  return raw_alloc(n);
}
void operator delete(void* p) noexcept {
  raw_free(p);
}
void operator delete[](void* p) noexcept {
  raw_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  raw_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  raw_free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  raw_free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  raw_free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  raw_free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  raw_free(p);
}
