// Large buffers on transparent huge pages where the kernel gives them on request (THP in
// "madvise" mode, Debian's default): one page fault per 2 MB instead of one per 4 KB. On the
// virtual machines we run on, the 4 KB faults of a 512x512x200 CT's few buffers were a third
// of the tracker's set-up (issue #15, docs/benchmarks.md). Only memory use changes, no value.
#pragma once
#include <cstddef>
#include <vector>

namespace lt {

// Asks for huge pages over the 2 MB-aligned part of [p, p + bytes). Best effort: a kernel
// without THP, or a range too small, leaves it as it was.
void advise_huge_pages(void* p, std::size_t bytes);

// v, which must be empty, gets capacity for n elements, not yet touched, on huge pages when
// large (>= 8 MB): fill it with assign or resize, which then fault 2 MB at a time.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
    v.reserve(n);
    if (n * sizeof(T) >= (std::size_t(8) << 20)) advise_huge_pages(v.data(), n * sizeof(T));
}

// n copies of `value` on huge pages (the constructor's vector(n, value) otherwise).
template <class T>
std::vector<T> huge_vector(std::size_t n, const T& value) {
    std::vector<T> v;
    reserve_huge(v, n);
    v.assign(n, value);
    return v;
}

}  // namespace lt
