#include "app/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace lt {

std::string format_duration(double s) {
    if (!std::isfinite(s) || s < 0) return "?";
    const long t = std::lround(s);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
    return buf;
}

std::string progress_text(const std::string& label, std::size_t done, std::size_t total, double elapsed_s,
                          const std::string& extra, bool bar, const std::string& unit) {
    done = std::min(done, total);
    const double rate = elapsed_s > 0 ? double(done) / elapsed_s : NAN;
    const double left = done > 0 && std::isfinite(rate) && rate > 0 ? double(total - done) / rate : NAN;
    char nums[128];
    std::snprintf(nums, sizeof nums, "%zu/%zu", done, total);
    std::string s = label;
    if (bar) {
        const int width = 24, fill = total ? int(double(width) * double(done) / double(total)) : width;
        s += " [" + std::string(std::size_t(fill), '#') + std::string(std::size_t(width - fill), ' ') + "] " + nums;
    } else {
        s += std::string(": ") + nums + " (" + std::to_string(total ? done * 100 / total : 100) + "%)";
    }
    char r[64];
    if (std::isfinite(rate)) {
        std::snprintf(r, sizeof r, "  %.1f%s", rate, unit.c_str());
        s += r;
    }
    s += done == total ? "  " + format_duration(elapsed_s) + " total" : "  " + format_duration(left) + " left";
    if (!extra.empty()) s += "  " + extra;
    return s;
}

Progress::Progress(std::string label, std::size_t total, bool quiet, std::FILE* out)
    : Progress(std::move(label), total, quiet, isatty(fileno(out)) != 0, out) {}

Progress::Progress(std::string label, std::size_t total, bool quiet, bool terminal, std::FILE* out)
    : label_(std::move(label)), total_(total), quiet_(quiet || total == 0), terminal_(terminal), out_(out),
      t0_(Clock::now()), last_(t0_) {}

Progress::~Progress() { finish(extra_); }

void Progress::update(std::size_t done, const std::string& extra) {
    done_ = std::min(done, total_);
    extra_ = extra;
    if (quiet_ || finished_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    const double elapsed = std::chrono::duration<double>(now - t0_).count();
    if (done_ == total_) return finish(extra);
    if (terminal_) {
        if (since < 0.1 && done_ != 1) return;  // at most ten redraws a second
        std::fprintf(out_, "\r%s\033[K", progress_text(label_, done_, total_, elapsed, extra, true).c_str());
    } else {
        // A log gets a line per tenth of the work or every 10 s, whichever comes first.
        const bool tenth = done_ * 10 / total_ != last_done_ * 10 / total_;
        if (!tenth && since < 10.0) return;
        std::fprintf(out_, "%s\n", progress_text(label_, done_, total_, elapsed, extra, false).c_str());
    }
    std::fflush(out_);
    last_ = now;
    last_done_ = done_;
}

void Progress::finish(const std::string& extra) {
    if (quiet_ || finished_) return;
    finished_ = true;
    if (done_ == 0 && !terminal_) return;  // nothing happened: no line in a log
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
    std::fprintf(out_, terminal_ ? "\r%s\033[K\n" : "%s\n", progress_text(label_, done_, total_, elapsed, extra, terminal_).c_str());
    std::fflush(out_);
}

}  // namespace lt
