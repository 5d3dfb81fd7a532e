// The projections of a series, read and decoded on a thread of their own, in acquisition order,
// into a small bounded queue the tracker takes them from (issue #15): loading overlaps tracking.
//
// Batch: every planned file is on disk. Follow (`track --follow`, `view --follow`): the files
// appear while the scan runs. A frame counts once it reads whole: missing, or failing to read
// (a file still being written is short of what its format needs, and the readers refuse a
// truncated file), it is waited for and tried again, never misread. The feed ends when every
// planned frame has been delivered, or when `timeout_s` passes without a new one.
//
// A frame the scanner dropped (never written) or wrote unreadable must not end a live scan: once a
// later planned frame's file is there, the awaited one has `skip_after_s` more to read whole, and
// is then skipped (listed with its last reason; it has no row) and the feed goes on.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"

namespace lt {

struct FollowOptions {
    bool follow = false;     // wait for frames to appear (else a missing file is an InputError)
    double timeout_s = 30.0; // follow: give up after this long without a new frame
    double poll_s = 0.002;   // follow: how often the awaited file is looked at
    double skip_after_s = 2.0;  // follow: a later frame's file is there and the awaited one still does
                                // not read this long after: it is skipped
};

// A planned frame the follower went on without, and why.
struct SkippedFrame {
    std::size_t index = 0;
    std::string reason;
};

struct FedFrame {
    std::size_t index = 0;
    ImageF image;
    double load_s = 0.0;  // reading and decoding it (the successful try)
    // When the frame was complete: follow, the file's modification time (a writer's last byte;
    // a rename keeps it); batch, when it was read.
    std::chrono::system_clock::time_point complete;
};

// Follow: waits until `path` (the geometry, written before any frame) exists; InputError naming it
// when it has not appeared within timeout_s.
void wait_for_path(const std::string& path, const FollowOptions& opts);

// The frame file of projection i (resolved against the geometry's folder).
std::string frame_path(const CbctGeometry& g, std::size_t i);

// Follow: one try at projection i: the frame when its file reads whole, nullopt when it is not
// there yet or does not read yet (`why` says what was wrong, for the timeout's message).
std::optional<FedFrame> try_frame(const CbctGeometry& g, std::size_t i, std::string* why);

// Follow: the wait for projection i of g's first `count`, one look (poll) at a time. Shared by
// the batch feed and the workstation's tracker.
class FrameWait {
public:
    enum class State { Ready, Waiting, Skipped, TimedOut };
    FrameWait(const CbctGeometry& g, std::size_t count, const FollowOptions& opts, std::size_t i);
    // One try: Ready (take() has the frame), Waiting (look again after poll_s), Skipped (a later
    // frame is there and this one did not read within skip_after_s), TimedOut (no frame within
    // timeout_s of the wait's start). why() says what was wrong with the frame's file.
    State poll();
    FedFrame take() { return std::move(*frame_); }
    const std::string& why() const { return why_; }
    std::size_t index() const { return i_; }

private:
    bool later_frame_there() const;
    const CbctGeometry& g_;
    std::size_t count_, i_;
    FollowOptions opts_;
    std::chrono::steady_clock::time_point since_;
    std::optional<std::chrono::steady_clock::time_point> later_since_;  // when a later frame's file was first seen
    std::optional<std::chrono::steady_clock::time_point> last_later_look_;  // when the later frames were last looked for
    std::optional<FedFrame> frame_;
    std::string why_;
};

class FrameFeed {
public:
    // Frames 0..count-1 of g (which must outlive the feed); at most `capacity` decoded frames wait.
    FrameFeed(const CbctGeometry& g, std::size_t count, FollowOptions opts, std::size_t capacity = 4);
    ~FrameFeed();  // stops the loader and joins it
    FrameFeed(const FrameFeed&) = delete;
    FrameFeed& operator=(const FrameFeed&) = delete;

    // The next frame in order; nullopt at the end (all delivered, or a follow timeout: see
    // end_reason()). A reading error of the loader (batch: any; follow: none, it waits) is
    // rethrown here.
    std::optional<FedFrame> next();
    // Why the feed ended before delivering every frame ("" when it did not).
    std::string end_reason() const;
    // Follow: the planned frames it went on without (in order).
    std::vector<SkippedFrame> skipped() const;

private:
    void run();
    // Blocks in follow mode; nullopt on timeout/stop, or with `skipped` set for a frame gone without.
    std::optional<FedFrame> load(std::size_t i, bool& skipped);
    bool stopping() const;

    const CbctGeometry& g_;
    const std::size_t count_;
    const FollowOptions opts_;
    const std::size_t capacity_;
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<FedFrame> queue_;
    bool done_ = false, stop_ = false;
    std::exception_ptr error_;
    std::string end_reason_;
    std::vector<SkippedFrame> skipped_;
    std::thread thread_;
};

}  // namespace lt
