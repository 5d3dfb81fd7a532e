// Faults (#17 item 4): a writer killed with SIGKILL at random points, hundreds of times, while
// it rewrites track.csv, summary.json, a report PNG and annotations.json through the
// writers lungtrack uses. After every kill each file must be a complete earlier version: the
// readers accept it and every row carries one version number. A forked child does the writing
// (the parent never touches OpenImageIO or threads, so the fork is clean).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/annotations.h"
#include "app/report.h"
#include "app/track_csv.h"
#include "app/workstation_data.h"
#include "core/atomic_file.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace lt;

namespace {

constexpr int kProjections = 40;

CbctGeometry small_geometry() { return test::stack_geometry(64, 48, kProjections, "p.mha"); }

// Version v of every file: each row/field carries v, so a file mixing two versions shows.
void write_version(const std::string& dir, int v, const CbctGeometry& g) {
    std::vector<TrackResult> results(kProjections);
    for (int i = 0; i < kProjections; ++i) {
        TrackResult& r = results[std::size_t(i)];
        r.index = std::size_t(i);
        r.angle_deg = g.projections[std::size_t(i)].angle_deg;
        r.u_px = v;
        r.v_px = i;
        r.cc_first = r.cc_second = 0.5;
        r.status = TrackStatus::Ok;
        r.first = RectI{1, 2, 10, 10};
        r.second = RectI{3, 4, 5, 5};
    }
    write_text_atomically(dir + "/track.csv", track_csv(results, {}, g));
    nlohmann::json s = {{"version_written", v}, {"projections", kProjections},
                        {"padding", std::string(std::size_t(20000), 'x')}};
    write_text_atomically(dir + "/summary.json", s.dump(2) + "\n");
    ImageF projection;
    projection.width = 64;
    projection.height = 48;
    projection.px.assign(std::size_t(64 * 48), float(v % 7));
    write_projection_report_png(dir + "/trajectory.png", projection, results[0], TruthPoint{}, "version " + std::to_string(v));
    Annotations a;
    for (int i = 0; i < kProjections; i += 3) a.set_miss(i, "version " + std::to_string(v));
    a.save(dir + "/annotations.json");
}

// Forks a writer that writes version `first`, `first`+1, ... until it is killed (or, with
// `once`, writes one version and exits). Returns its pid.
pid_t start_writer(const std::string& dir, int first, bool once, const CbctGeometry& g) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        for (int v = first;; ++v) {
            write_version(dir, v, g);
            if (once) ::_exit(0);
        }
    }
    return pid;
}

bool png_complete(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    static const std::string sig = "\x89PNG\r\n\x1a\n";
    // A PNG ends with the IEND chunk: length 0, "IEND", its fixed CRC.
    static const std::string iend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
    return b.size() > sig.size() + iend.size() && b.compare(0, sig.size(), sig) == 0 &&
           b.compare(b.size() - iend.size(), iend.size(), iend) == 0;
}

// Each file is one complete version; returns the track.csv version.
int check_files(const std::string& dir, int iteration) {
    SCOPED_TRACE("after kill " + std::to_string(iteration));
    int version = -1;
    const std::vector<TrackRow> rows = read_track_csv(dir + "/track.csv");
    EXPECT_EQ(rows.size(), std::size_t(kProjections));
    for (const TrackRow& r : rows) {
        if (version < 0) version = int(r.u_px);
        EXPECT_EQ(r.u_px, version) << "track.csv mixes versions";
    }
    std::ifstream sf(dir + "/summary.json");
    std::stringstream ss;
    ss << sf.rdbuf();
    const nlohmann::json s = nlohmann::json::parse(ss.str());  // throws (fails the test) if partial
    EXPECT_EQ(s.at("projections").get<int>(), kProjections);
    EXPECT_TRUE(png_complete(dir + "/trajectory.png"));
    const Annotations a = Annotations::load(dir + "/annotations.json", kProjections);
    EXPECT_EQ(a.count(), std::size_t((kProjections + 2) / 3));
    const std::string note = a.note(0);
    for (const auto& [index, n] : a.misses()) EXPECT_EQ(n, note) << "annotations.json mixes versions";
    return version;
}

}  // namespace

TEST(AtomicKill, KilledWritersAlwaysLeaveACompletePreviousFile) {
    const std::string dir = test::scratch_dir("atomic_kill");
    const CbctGeometry g = small_geometry();
    // Version 0, written by a child that finishes: the previous good files.
    const pid_t seed = start_writer(dir, 0, true, g);
    int st = 0;
    ASSERT_EQ(::waitpid(seed, &st, 0), seed);
    ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    ASSERT_EQ(check_files(dir, 0), 0);

    // One version takes a few tens of milliseconds (four files, each fsynced): kills at 0..60 ms
    // land before, inside and between the writes.
    std::mt19937 rng(20261216);
    std::uniform_int_distribution<int> delay_us(0, 60000);
    const int iterations = 300;
    int next = 1, advanced = 0;
    std::size_t leftovers = 0;
    for (int it = 1; it <= iterations && !HasFailure(); ++it) {
        const pid_t pid = start_writer(dir, next, false, g);
        ASSERT_GT(pid, 0);
        ::usleep(useconds_t(delay_us(rng)));
        ::kill(pid, SIGKILL);
        ASSERT_EQ(::waitpid(pid, &st, 0), pid);
        ASSERT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL);
        const int v = check_files(dir, it);
        if (v >= next) advanced++;
        next = std::max(next, v + 1) + 1000;  // versions of later runs never repeat earlier ones
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().filename().string().find(".tmp-") != std::string::npos) {
                ++leftovers;
                fs::remove(e.path());
            }
    }
    // The kills really landed both after complete writes and in the middle of one (a temporary
    // left behind): otherwise this test would prove nothing.
    EXPECT_GT(advanced, iterations / 10);
    EXPECT_GT(leftovers, std::size_t(iterations / 10));
    std::printf("kills %d: files advanced %d times, %zu temporaries left by interrupted writes\n", iterations,
                advanced, leftovers);
}
