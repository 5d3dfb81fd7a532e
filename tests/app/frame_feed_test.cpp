// The loader of `track` (app/frame_feed.h): frames in order from their own thread; in follow mode
// a frame that is missing or half-written is waited for, never misread, and the feed ends on
// its timeout with what it was waiting for; a frame the scanner dropped or wrote unreadable is
// skipped once later frames are there, so one bad frame does not end a live scan.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "app/frame_feed.h"
#include "core/errors.h"
#include "io/projection_io.h"
#include "support/test_support.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

// A geometry of n frames proj_K.exr in `dir`; the first `written` of them on disk.
CbctGeometry exr_series(const std::string& dir, int n, int written) {
    CbctGeometry g;
    g.sad_mm = 1000.0;
    g.sid_mm = 1500.0;
    g.detector = DetectorSpec{40, 32, 1.0, 1.0};
    g.base_dir = dir;
    for (int k = 0; k < n; ++k) {
        ProjectionEntry e;
        e.file = "proj_" + std::to_string(k) + ".exr";
        e.angle_deg = 90.0 - k;
        e.time_s = 0.1 * k;
        g.projections.push_back(e);
        if (k < written) write_exr(dir + "/" + e.file, test::textured(40, 32, 1.0, 0.3, unsigned(k + 1)));
    }
    return g;
}

std::string bytes_of(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& b, std::ios::openmode mode = std::ios::trunc) {
    std::ofstream out(path, std::ios::binary | mode);
    out.write(b.data(), std::streamsize(b.size()));
}

TEST(FrameFeed, HalfWrittenFrameIsNotReadUntilComplete) {
    const std::string dir = test::scratch_dir("frame_feed_half");
    const CbctGeometry g = exr_series(dir, 2, 2);
    const std::string path = frame_path(g, 1), whole = bytes_of(path);
    ASSERT_GT(whole.size(), 1000u);
    std::string why;
    fs::remove(path);
    EXPECT_FALSE(try_frame(g, 1, &why));
    EXPECT_NE(why.find("not there yet"), std::string::npos) << why;
    // Every prefix a writer can leave behind is refused, none is misread.
    for (std::size_t cut : {std::size_t(8), whole.size() / 3, whole.size() / 2, whole.size() - 4}) {
        write_bytes(path, whole.substr(0, cut));
        why.clear();
        EXPECT_FALSE(try_frame(g, 1, &why)) << "read " << cut << " of " << whole.size() << " bytes";
        EXPECT_FALSE(why.empty());
    }
    write_bytes(path, whole);
    const std::optional<FedFrame> f = try_frame(g, 1, &why);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->image.px, load_projection(g, 1).px);
    EXPECT_EQ(f->index, 1u);
}

TEST(FrameFeed, BatchDeliversInOrderThenTheReadingError) {
    const std::string dir = test::scratch_dir("frame_feed_batch");
    const CbctGeometry g = exr_series(dir, 5, 3);  // frames 3 and 4 are missing
    FrameFeed feed(g, g.projections.size(), FollowOptions{}, 2);
    for (std::size_t k = 0; k < 3; ++k) {
        const std::optional<FedFrame> f = feed.next();
        ASSERT_TRUE(f);
        EXPECT_EQ(f->index, k);
        EXPECT_EQ(f->image.px, load_projection(g, k).px);
    }
    EXPECT_THROW(feed.next(), InputError);
}

TEST(FrameFeed, FollowWaitsForLateFramesAndEndsOnItsTimeout) {
    const std::string dir = test::scratch_dir("frame_feed_follow");
    const CbctGeometry g = exr_series(dir, 4, 1);
    const std::string f1 = frame_path(g, 1), f2 = frame_path(g, 2);
    const CbctGeometry all = exr_series(test::scratch_dir("frame_feed_follow_src"), 4, 4);
    const std::string b1 = bytes_of(frame_path(all, 1)), b2 = bytes_of(frame_path(all, 2));
    FollowOptions o;
    o.follow = true;
    o.timeout_s = 0.6;
    FrameFeed feed(g, g.projections.size(), o);
    // Frame 1 arrives late, frame 2 in two halves with a pause between (written in place).
    std::thread writer([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
        write_bytes(f1, b1);
        write_bytes(f2, b2.substr(0, b2.size() / 2));
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        write_bytes(f2, b2.substr(b2.size() / 2), std::ios::app);
    });
    for (std::size_t k = 0; k < 3; ++k) {
        const std::optional<FedFrame> f = feed.next();
        ASSERT_TRUE(f) << "frame " << k << ": " << feed.end_reason();
        EXPECT_EQ(f->index, k);
        EXPECT_EQ(f->image.px, load_projection(all, k).px) << "frame " << k;
    }
    writer.join();
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(feed.next());  // frame 3 never comes
    EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.3);
    EXPECT_NE(feed.end_reason().find("waiting for frame 3"), std::string::npos) << feed.end_reason();
    EXPECT_NE(feed.end_reason().find("after 3 of 4"), std::string::npos) << feed.end_reason();
}

// Polls `w` until it leaves Waiting (or 5 s); the state it ends in and after how long.
std::pair<FrameWait::State, double> settle(FrameWait& w) {
    const auto t0 = std::chrono::steady_clock::now();
    FrameWait::State s = FrameWait::State::Waiting;
    while ((s = w.poll()) == FrameWait::State::Waiting &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 5.0)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    return {s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

TEST(FrameFeed, AFrameIsSkippedOnlyOnceALaterOneIsThereAndItStillDoesNotRead) {
    const std::string dir = test::scratch_dir("frame_feed_skip");
    const CbctGeometry g = exr_series(dir, 4, 4);
    const std::string f1 = frame_path(g, 1), b1 = bytes_of(f1);
    FollowOptions o;
    o.follow = true;
    o.timeout_s = 3.0;
    o.skip_after_s = 0.3;
    // Dropped: frame 1 never written, frame 2 there: skipped after the grace, not before.
    fs::remove(f1);
    {
        FrameWait w(g, 4, o, 1);
        const auto [s, t] = settle(w);
        EXPECT_EQ(s, FrameWait::State::Skipped);
        EXPECT_TRUE(t >= 0.3 && t < 2.0) << t;
        EXPECT_NE(w.why().find("not there yet"), std::string::npos) << w.why();
    }
    // Unreadable: skipped likewise, with the reader's reason.
    write_bytes(f1, "garbage, not an EXR");
    {
        FrameWait w(g, 4, o, 1);
        EXPECT_EQ(settle(w).first, FrameWait::State::Skipped);
        EXPECT_NE(w.why().find(f1), std::string::npos) << w.why();
        EXPECT_EQ(w.why().find("not there yet"), std::string::npos) << w.why();
    }
    // Half-written, completed within the grace: read, not skipped.
    write_bytes(f1, b1.substr(0, b1.size() / 2));
    {
        FrameWait w(g, 4, o, 1);
        std::thread finish([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            write_bytes(f1, b1.substr(b1.size() / 2), std::ios::app);
        });
        const FrameWait::State s = settle(w).first;
        finish.join();
        ASSERT_EQ(s, FrameWait::State::Ready);
        EXPECT_EQ(w.take().image.px, load_projection(g, 1).px);
    }
    // The last planned frame missing, nothing after it: waited for until the timeout, never skipped.
    fs::remove(frame_path(g, 3));
    o.timeout_s = 0.6;
    {
        FrameWait w(g, 4, o, 3);
        const auto [s, t] = settle(w);
        EXPECT_EQ(s, FrameWait::State::TimedOut);
        EXPECT_GE(t, 0.6);
    }
}

TEST(FrameFeed, FollowGoesOnWithoutADroppedFrame) {
    const std::string dir = test::scratch_dir("frame_feed_drop");
    const CbctGeometry g = exr_series(dir, 4, 4);
    fs::remove(frame_path(g, 1));
    FollowOptions o;
    o.follow = true;
    o.timeout_s = 3.0;
    o.skip_after_s = 0.2;
    FrameFeed feed(g, g.projections.size(), o);
    for (std::size_t k : {0u, 2u, 3u}) {
        const std::optional<FedFrame> f = feed.next();
        ASSERT_TRUE(f) << "frame " << k << ": " << feed.end_reason();
        EXPECT_EQ(f->index, k);
    }
    EXPECT_FALSE(feed.next());
    EXPECT_EQ(feed.end_reason(), "");
    const std::vector<SkippedFrame> skipped = feed.skipped();
    ASSERT_EQ(skipped.size(), 1u);
    EXPECT_EQ(skipped[0].index, 1u);
}

}  // namespace
}  // namespace lt
