// Counts the heap this test process holds, so the memory-bound tests can check the peak an
// operation needs. Replaces the global (non-aligned) operator new/delete of test_numerics only.
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "numerics/numerics_support.h"

namespace {
std::atomic<std::size_t> g_live{0}, g_peak{0};

void* take(std::size_t n) {
    void* p = std::malloc(n ? n : 1);
    if (!p) return nullptr;
    const std::size_t live = g_live.fetch_add(malloc_usable_size(p)) + malloc_usable_size(p);
    std::size_t peak = g_peak.load();
    while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
    }
    return p;
}
void give(void* p) noexcept {
    if (!p) return;
    g_live.fetch_sub(malloc_usable_size(p));
    std::free(p);
}
}  // namespace

void* operator new(std::size_t n) {
    if (void* p = take(n)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    if (void* p = take(n)) return p;
    throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return take(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return take(n); }
void operator delete(void* p) noexcept { give(p); }
void operator delete[](void* p) noexcept { give(p); }
void operator delete(void* p, std::size_t) noexcept { give(p); }
void operator delete[](void* p, std::size_t) noexcept { give(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { give(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { give(p); }

namespace lt::numerics {
std::size_t heap_live_bytes() { return g_live.load(); }
std::size_t heap_peak_bytes() { return g_peak.load(); }
void heap_reset_peak() { g_peak.store(g_live.load()); }
}  // namespace lt::numerics
