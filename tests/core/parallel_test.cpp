// parallel_for: every index exactly once, whatever the work per chunk and the thread count;
// huge_vector: the values asked for.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "core/huge_pages.h"
#include "core/parallel.h"

namespace lt {
namespace {

TEST(ParallelFor, EveryIndexOnceWithUnevenChunks) {
    for (int threads : {1, 2, 3, 7})
        for (int grain : {1, 3, 16}) {
            const int n = 101;
            std::vector<std::atomic<int>> seen(n);
            parallel_for(n, [&](int b, int e) {
                // Chunks of `grain`, or the whole range at once on one thread.
                if (!(b < e && (e - b <= grain || (threads == 1 && b == 0 && e == n))))
                    ADD_FAILURE() << "chunk " << b << ".." << e << " with grain " << grain;
                // The first chunks are slow: the other threads must take the rest meanwhile.
                if (b < grain) std::this_thread::sleep_for(std::chrono::milliseconds(5));
                for (int i = b; i < e; ++i) seen[std::size_t(i)]++;
            }, grain, threads);
            for (int i = 0; i < n; ++i)
                if (seen[std::size_t(i)] != 1) ADD_FAILURE() << "index " << i << " seen " << seen[std::size_t(i)] << " times";
        }
}

TEST(ParallelFor, RethrowsAChunksException) {
    EXPECT_THROW(parallel_for(50, [](int b, int) {
        if (b == 20) throw std::runtime_error("chunk 20");
    }, 1, 2), std::runtime_error);
}

TEST(HugePages, HugeVectorHoldsItsValues) {
    const std::size_t n = (std::size_t(24) << 20) / sizeof(float);  // over the 8 MB threshold
    const std::vector<float> v = huge_vector(n, 2.5f);
    ASSERT_EQ(v.size(), n);
    for (std::size_t i = 0; i < n; i += 4099)
        if (!(v[i] == 2.5f)) ADD_FAILURE() << "element " << i << " is " << v[i];
    EXPECT_EQ(v.back(), 2.5f);
    const std::vector<char> small = huge_vector(std::size_t(10), char(7));
    EXPECT_EQ(small, std::vector<char>(10, char(7)));
}

}  // namespace
}  // namespace lt
