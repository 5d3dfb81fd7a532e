// Progress of long work (track, bench, convert, report) on stderr: on a terminal a bar
// redrawn in place with done/total, rate and time left; otherwise (a log, a pipe) a plain
// line every 10 % or 10 s. Nothing with quiet.
#pragma once
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>

namespace lt {

// One rendering of the state, without '\r' or '\n' (pure: tested).
// bar: "track [##########          ] 120/660  14.2/s  0:38 left  weak 3"
// line: "track: 120/660 (18%)  14.2/s  0:38 left  weak 3"
std::string progress_text(const std::string& label, std::size_t done, std::size_t total, double elapsed_s,
                          const std::string& extra, bool bar, const std::string& unit = "/s");
// "0:38", "12:05", "1:02:03"; "?" when not finite.
std::string format_duration(double seconds);

class Progress {
public:
    // total 0: nothing to show. out: stderr unless a test gives another stream.
    Progress(std::string label, std::size_t total, bool quiet, std::FILE* out = stderr);
    Progress(std::string label, std::size_t total, bool quiet, bool terminal, std::FILE* out);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    void update(std::size_t done, const std::string& extra = {});
    void finish(const std::string& extra = {});  // the last state, once; the destructor calls it

private:
    using Clock = std::chrono::steady_clock;
    std::string label_;
    std::size_t total_, done_ = 0;
    bool quiet_, terminal_, finished_ = false;
    std::FILE* out_;
    Clock::time_point t0_, last_;
    std::size_t last_done_ = 0;
    std::string extra_;
};

}  // namespace lt
