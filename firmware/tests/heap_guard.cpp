#include "heap_guard.hpp"

#include <atomic>
#include <cstddef>

namespace {
std::atomic<long> count{0};
}

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __wrap_malloc(std::size_t n) { ++count; return __real_malloc(n); }
void* __wrap_calloc(std::size_t a, std::size_t b) { ++count; return __real_calloc(a, b); }
void* __wrap_realloc(void* p, std::size_t n) { ++count; return __real_realloc(p, n); }
}

namespace heap_guard {
long allocations() { return count.load(); }
}

// Replacement global allocation functions: every operator new is counted too.
#include <cstdlib>
#include <new>
void* operator new(std::size_t n) {
    void* p = __wrap_malloc(n ? n : 1);
    if (!p) std::abort();
    return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
