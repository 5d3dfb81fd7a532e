#include "app/frame_feed.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sys/stat.h>

#include "core/errors.h"
#include "core/memory_budget.h"
#include "io/projection_io.h"

namespace lt {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Size and modification time of a file (nullopt when it is not there).
struct FileStamp {
    long long size = 0;
    std::chrono::system_clock::time_point mtime;
    bool operator==(const FileStamp& o) const { return size == o.size && mtime == o.mtime; }
};
std::optional<FileStamp> stamp(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
    FileStamp s;
    s.size = st.st_size;
    s.mtime = std::chrono::system_clock::time_point(std::chrono::duration_cast<std::chrono::system_clock::duration>(
        std::chrono::seconds(st.st_mtim.tv_sec) + std::chrono::nanoseconds(st.st_mtim.tv_nsec)));
    return s;
}

}  // namespace

void wait_for_path(const std::string& path, const FollowOptions& opts) {
    const auto t0 = Clock::now();
    std::error_code ec;
    while (!fs::exists(path, ec)) {
        if (seconds_since(t0) > opts.timeout_s) {
            char msg[120];
            std::snprintf(msg, sizeof msg, "did not appear within %.1f s (--timeout-s)", opts.timeout_s);
            throw InputError(path, msg);
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(opts.poll_s));
    }
}

std::string frame_path(const CbctGeometry& g, std::size_t i) {
    fs::path p(g.projections.at(i).file);
    if (p.is_relative() && !g.base_dir.empty()) p = fs::path(g.base_dir) / p;
    return p.string();
}

std::optional<FedFrame> try_frame(const CbctGeometry& g, std::size_t i, std::string* why) {
    const std::string path = frame_path(g, i);
    const std::optional<FileStamp> before = stamp(path);
    if (!before) {
        if (why) *why = path + ": not there yet";
        return std::nullopt;
    }
    FedFrame f;
    f.index = i;
    const auto t0 = Clock::now();
    try {
        f.image = load_projection(g, i);
    } catch (const InputError& e) {  // short of what its format needs: still being written
        if (why) *why = e.what();
        return std::nullopt;
    }
    f.load_s = seconds_since(t0);
    // Written to while we read it: what we read may mix two states of the file.
    const std::optional<FileStamp> after = stamp(path);
    if (!after || !(*after == *before)) {
        if (why) *why = path + ": changed while it was read";
        return std::nullopt;
    }
    f.complete = before->mtime;
    return f;
}

FrameWait::FrameWait(const CbctGeometry& g, std::size_t count, const FollowOptions& opts, std::size_t i)
    : g_(g), count_(std::min(count, g.projections.size())), i_(i), opts_(opts), since_(Clock::now()) {}

// The scanner writes in order: a file of one of the next few planned frames means it has gone past
// this one (a look at their names only: stat, no read).
bool FrameWait::later_frame_there() const {
    constexpr std::size_t kLookahead = 8;
    for (std::size_t j = i_ + 1; j < count_ && j <= i_ + kLookahead; ++j)
        if (stamp(frame_path(g_, j))) return true;
    return false;
}

FrameWait::State FrameWait::poll() {
    if ((frame_ = try_frame(g_, i_, &why_))) return State::Ready;
    if (seconds_since(since_) > opts_.timeout_s) return State::TimedOut;
    // The later frames are looked for at most every kLaterLook_s: up to eight stats on each 2 ms
    // poll would be ~270 per 67 ms frame interval, and the skip waits seconds anyway.
    constexpr double kLaterLook_s = 0.05;
    if (!later_since_ && (!last_later_look_ || seconds_since(*last_later_look_) >= kLaterLook_s)) {
        last_later_look_ = Clock::now();
        if (later_frame_there()) later_since_ = *last_later_look_;
    }
    if (later_since_ && seconds_since(*later_since_) > opts_.skip_after_s) return State::Skipped;
    return State::Waiting;
}

FrameFeed::FrameFeed(const CbctGeometry& g, std::size_t count, FollowOptions opts, std::size_t capacity)
    : g_(g), count_(std::min(count, g.projections.size())), opts_(opts), capacity_([&] {
          // The queue within the memory budget (a frame is detector-sized floats).
          const std::size_t frame_bytes = std::size_t(std::max(1, g.detector.cols)) * std::size_t(std::max(1, g.detector.rows)) * 4;
          return std::max<std::size_t>(1, std::min(capacity, memory_budget_bytes() / 4 / frame_bytes));
      }()) {
    thread_ = std::thread([this] { run(); });
}

FrameFeed::~FrameFeed() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    changed_.notify_all();
    if (thread_.joinable()) thread_.join();
}

bool FrameFeed::stopping() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stop_;
}

std::optional<FedFrame> FrameFeed::load(std::size_t i, bool& skipped) {
    skipped = false;
    if (!opts_.follow) {
        FedFrame f;
        f.index = i;
        const auto t0 = Clock::now();
        f.image = load_projection(g_, i);
        f.load_s = seconds_since(t0);
        f.complete = std::chrono::system_clock::now();
        return f;
    }
    FrameWait wait(g_, count_, opts_, i);
    while (!stopping()) {
        switch (wait.poll()) {
            case FrameWait::State::Ready: return wait.take();
            case FrameWait::State::Skipped: {
                std::lock_guard<std::mutex> lock(mutex_);
                skipped_.push_back(SkippedFrame{i, wait.why()});
                skipped = true;
                return std::nullopt;
            }
            case FrameWait::State::TimedOut: {
                std::lock_guard<std::mutex> lock(mutex_);
                char head[160];
                std::snprintf(head, sizeof head, "no new frame for %.1f s: stopped after %zu of %zu planned frames, waiting for frame %zu (",
                              opts_.timeout_s, i - skipped_.size(), count_, i);
                end_reason_ = head + wait.why() + ")";
                return std::nullopt;
            }
            case FrameWait::State::Waiting: break;
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(opts_.poll_s));
    }
    return std::nullopt;
}

void FrameFeed::run() {
    try {
        for (std::size_t i = 0; i < count_; ++i) {
            bool skipped = false;
            std::optional<FedFrame> f = load(i, skipped);
            if (skipped) continue;
            if (!f) break;
            std::unique_lock<std::mutex> lock(mutex_);
            changed_.wait(lock, [&] { return stop_ || queue_.size() < capacity_; });
            if (stop_) break;
            queue_.push_back(std::move(*f));
            changed_.notify_all();
        }
    } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    changed_.notify_all();
}

std::optional<FedFrame> FrameFeed::next() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !queue_.empty() || done_; });
    if (!queue_.empty()) {
        FedFrame f = std::move(queue_.front());
        queue_.pop_front();
        changed_.notify_all();
        return f;
    }
    if (error_) std::rethrow_exception(error_);
    return std::nullopt;
}

std::vector<SkippedFrame> FrameFeed::skipped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return skipped_;
}

std::string FrameFeed::end_reason() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return end_reason_;
}

}  // namespace lt
