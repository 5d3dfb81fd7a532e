// `lungtrack track --follow` on a scan being written (issue #15): a series replayed by
// `lungtrack replay` is tracked as it arrives to the positions the batch track finds, with the
// latency block in summary.json; a frame written in two halves is waited for, not misread; the
// scan that stops early ends on the timeout with the results of what was tracked.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "io/geometry_json.h"
#include "support/test_support.h"

namespace lt {
namespace {

namespace fs = std::filesystem;

const std::string& small_phantom() {
    static const std::string dir = [] {
        const std::string d = test::scratch_dir("track_follow_small_" + std::to_string(getpid()));
        const test::RunResult r = test::run_lungtrack("synth --preset small --out " + d);
        if (r.exit_status != 0) ADD_FAILURE() << "synth failed: " << r.output;
        return d;
    }();
    return dir;
}

std::string read_text(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// index, angle, u_px, v_px, status of every row of a track.csv (the text as written).
std::vector<std::string> positions(const std::string& csv_path) {
    std::istringstream csv(read_text(csv_path));
    std::string line;
    std::getline(csv, line);
    std::vector<std::string> out;
    while (std::getline(csv, line)) {
        std::stringstream ss(line);
        std::string f, row;
        for (int c = 0; c < 7 && std::getline(ss, f, ','); ++c)
            if (c != 4 && c != 5) row += f + ",";
        out.push_back(row);
    }
    return out;
}

std::string case_args(const std::string& d, const std::string& geometry) {
    return "--ct " + d + "/ct.mha --tumor " + d + "/tumor.mha --geometry " + geometry + " --quiet";
}

TEST(TrackFollow, ReplayedScanIsTrackedAsTheBatchWithItsLatency) {
    const std::string& d = small_phantom();
    const std::string batch = test::scratch_dir("follow_batch"), live = test::scratch_dir("follow_live"),
                      out = test::scratch_dir("follow_out");
    // --follow registers no setup pose (the frames are not there yet): neither does the batch here.
    const test::RunResult rb =
        test::run_lungtrack("track " + case_args(d, d + "/geometry.json") + " --register-pose off --out " + batch);
    ASSERT_EQ(rb.exit_status, 0) << rb.output;
    fs::remove_all(live);  // the follower waits for the geometry too
    // The follower first (it builds its scene, then waits for the scan), the replay at a high
    // rate once it is ready.
    const std::string log = out + "/track.log";
    const test::RunResult rf = test::run_lungtrack(
        "track " + case_args(d, live + "/geometry.json") + " --follow --timeout-s 30 --out " + out + " > " + log +
        " 2>&1 & pid=$!; until grep -q 'track: ready' " + log + " || ! kill -0 $pid 2>/dev/null; do sleep 0.05; done; " +
        LT_BINARY + " replay --from " + d + " --to " + live + " --fps 120 --quiet > " + out + "/replay.log 2>&1; wait $pid");
    const std::string output = read_text(log);
    ASSERT_EQ(rf.exit_status, 0) << output << rf.output;
    EXPECT_NE(output.find("latency (file complete -> row written)"), std::string::npos) << output;
    EXPECT_NE(read_text(out + "/replay.log").find("replay: 72 frames"), std::string::npos) << read_text(out + "/replay.log");

    const std::vector<std::string> a = positions(batch + "/track.csv"), b = positions(out + "/track.csv");
    ASSERT_EQ(a.size(), 72u);
    EXPECT_EQ(a, b);
    EXPECT_EQ(positions(out + "/track.live.csv"), b);  // the rows as they were found
    const nlohmann::json s = nlohmann::json::parse(read_text(out + "/summary.json"));
    const auto& l = s["latency_ms"];
    ASSERT_TRUE(l.is_object()) << s.dump();
    EXPECT_EQ(l["frames"].get<int>(), 72);
    const double p50 = l["p50"].get<double>(), p95 = l["p95"].get<double>(), mx = l["max"].get<double>();
    EXPECT_TRUE(p50 >= 0.0 && p50 <= p95 && p95 <= mx && mx < 30000.0) << l.dump();
    EXPECT_EQ(s["follow"]["tracked_frames"].get<int>(), 72);
    EXPECT_EQ(s["follow"]["ended"].get<std::string>(), "all planned frames tracked");
    EXPECT_FALSE(nlohmann::json::parse(read_text(batch + "/summary.json")).contains("latency_ms"));  // follow only
}

// Writes frames of `g` (from `src`, the phantom's folder) into `live`; frame `split` in two
// halves in place, the second after the follower has tracked the frames before it and a pause.
void write_scan(const CbctGeometry& g, const std::string& src, const std::string& live, const std::string& out,
                std::size_t split, std::size_t stop_after) {
    for (std::size_t i = 0; i < stop_after; ++i) {
        const std::string bytes = read_text(src + "/" + g.projections[i].file);
        const fs::path to = fs::path(live) / g.projections[i].file;
        fs::create_directories(to.parent_path());
        if (i != split) {
            std::ofstream(to, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
            continue;
        }
        for (int wait = 0; wait < 2000; ++wait) {  // the follower has got this far (or 20 s)
            std::istringstream rows(read_text(out + "/track.live.csv"));
            std::size_t lines = 0;
            for (std::string l; std::getline(rows, l);) ++lines;
            if (lines >= split + 1) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        std::ofstream f(to, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size() / 2));
        f.flush();
        std::this_thread::sleep_for(std::chrono::milliseconds(400));
        f.write(bytes.data() + bytes.size() / 2, std::streamsize(bytes.size() - bytes.size() / 2));
    }
}

TEST(TrackFollow, HalfWrittenFrameIsWaitedForAndAnEarlyEndTimesOut) {
    const std::string& d = small_phantom();
    const std::string batch = test::scratch_dir("follow_half_batch"), live = test::scratch_dir("follow_half_live"),
                      out = test::scratch_dir("follow_half_out");
    CbctGeometry g = read_geometry_json(d + "/geometry.json");
    const test::RunResult rb =
        test::run_lungtrack("track " + case_args(d, d + "/geometry.json") + " --max-projections 8 --register-pose off --out " + batch);
    ASSERT_EQ(rb.exit_status, 0) << rb.output;
    g.projections.resize(10);  // 10 planned, 8 written: the scan stops early
    write_geometry_json(live + "/geometry.json", g);
    std::thread writer([&] { write_scan(g, d, live, out, 4, 8); });
    const test::RunResult rf =
        test::run_lungtrack("track " + case_args(d, live + "/geometry.json") + " --follow --timeout-s 2 --out " + out);
    writer.join();
    ASSERT_EQ(rf.exit_status, 0) << rf.output;
    EXPECT_NE(rf.output.find("stopped after 8 of 10 planned frames, waiting for frame 8"), std::string::npos) << rf.output;
    EXPECT_EQ(positions(batch + "/track.csv"), positions(out + "/track.csv"));
    const nlohmann::json s = nlohmann::json::parse(read_text(out + "/summary.json"));
    EXPECT_EQ(s["projections"].get<int>(), 8);
    EXPECT_EQ(s["follow"]["planned_frames"].get<int>(), 10);
    EXPECT_NE(s["follow"]["ended"].get<std::string>().find("no new frame for 2.0 s"), std::string::npos);
}

TEST(TrackFollow, ReplayRefusesWhatItCannotWriteFrameByFrame) {
    const std::string dir = test::scratch_dir("replay_stack");
    write_geometry_json(dir + "/geometry.json", test::stack_geometry(8, 8, 3, "stack.mha"));
    const test::RunResult r = test::run_lungtrack("replay --from " + dir + " --to " + dir + "/out");
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find("holds several frames"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/out/geometry.json"));
    const test::RunResult t = test::run_lungtrack("track --ct a --tumor b --geometry c --out d --timeout-s 3");
    EXPECT_EQ(t.exit_status, 2) << t.output;
    EXPECT_NE(t.output.find("--timeout-s: only with --follow"), std::string::npos) << t.output;
    const std::string& d = small_phantom();
    const test::RunResult p = test::run_lungtrack("track " + case_args(d, dir + "/none.json") +
                                                  " --follow --register-pose on --timeout-s 1 --out " + dir + "/o");
    EXPECT_EQ(p.exit_status, 2) << p.output;
    EXPECT_NE(p.output.find("--register-pose on: not with --follow"), std::string::npos) << p.output;
}

}  // namespace
}  // namespace lt
