// Split [0, n) into contiguous chunks over all hardware threads.
#pragma once
#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace lt {

inline int hardware_threads() {
    unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : int(n);
}

// fn(begin, end) runs on each chunk of `grain`; each thread takes the next chunk when it is
// done with its last, so uneven work (rays that miss the body) and a core shared with another
// thread (the frame loader) balance. Which thread runs a chunk never changes what it computes.
// Exceptions are rethrown here.
template <class Fn>
void parallel_for(int n, Fn&& fn, int grain = 16, int threads = 0) {
    if (n <= 0) return;
    if (threads <= 0) threads = hardware_threads();
    threads = std::min(threads, (n + grain - 1) / grain);
    if (threads <= 1) {
        fn(0, n);
        return;
    }
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(threads);
    std::atomic<int> next{0};
    for (int t = 0; t < threads; ++t) {
        pool.emplace_back([&, t] {
            try {
                for (int b = next.fetch_add(grain); b < n; b = next.fetch_add(grain)) fn(b, std::min(n, b + grain));
            } catch (...) {
                errors[t] = std::current_exception();
            }
        });
    }
    for (auto& th : pool) th.join();
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

}  // namespace lt
