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

// positions() without the index: the same scan under two geometries numbers its frames apart.
std::vector<std::string> without_index(std::vector<std::string> rows) {
    for (std::string& r : rows) r = r.substr(r.find(',') + 1);
    return rows;
}

// A scanner's awkward scan followed live: the gantry turning downwards and wrapping past 0°
// (native frames 9, 8, ..., 0, 71, 70, ...), one frame never written (dropped) and one written
// unreadable. The follower goes on without both once later frames are there (listed in
// summary.json with why, no row), and tracks the rest exactly as the batch tracks the same scan
// without them. Before, it waited for the dropped frame until the timeout and ended the scan there.
TEST(TrackFollow, ADroppedAndAnUnreadableFrameAreSkippedOnAScanTurningDownPastZero) {
    const std::string& d = small_phantom();
    const std::string batch_dir = test::scratch_dir("follow_skip_batch"), live = test::scratch_dir("follow_skip_live"),
                      out = test::scratch_dir("follow_skip_out");
    const CbctGeometry native = read_geometry_json(d + "/geometry.json");
    ASSERT_EQ(native.projections.size(), 72u);
    std::vector<std::size_t> order;
    for (int k = 9; k >= 0; --k) order.push_back(std::size_t(k));
    for (int k = 71; k >= 58; --k) order.push_back(std::size_t(k));
    constexpr std::size_t kDropped = 5, kUnreadable = 11;  // positions in `order`
    CbctGeometry scan = native, kept = native;
    scan.projections.clear();
    kept.projections.clear();
    const double dt = native.projections[1].time_s - native.projections[0].time_s;
    for (std::size_t i = 0; i < order.size(); ++i) {
        ProjectionEntry e = native.projections[order[i]];
        e.time_s = double(i) * dt;  // the scan's own clock
        scan.projections.push_back(e);
        if (i != kDropped && i != kUnreadable) kept.projections.push_back(e);
    }
    ASSERT_LT(scan.projections[10].angle_deg, scan.projections[9].angle_deg + 360.0);
    ASSERT_GT(scan.projections[10].angle_deg, 300.0);  // past 0° downwards: 0°, then 355°
    ASSERT_EQ(scan.projections[9].angle_deg, 0.0);
    // The batch reads the kept frames from the phantom's folder.
    write_geometry_json(batch_dir + "/geometry.json", [&] {
        CbctGeometry b = kept;
        for (ProjectionEntry& e : b.projections) e.file = (fs::path(d) / e.file).string();
        return b;
    }());
    const test::RunResult rb = test::run_lungtrack("track " + case_args(d, batch_dir + "/geometry.json") +
                                                   " --register-pose off --out " + batch_dir + "/out");
    ASSERT_EQ(rb.exit_status, 0) << rb.output;

    write_geometry_json(live + "/geometry.json", scan);
    std::thread writer([&] {
        for (std::size_t i = 0; i < order.size(); ++i) {
            const fs::path to = fs::path(live) / scan.projections[i].file;
            fs::create_directories(to.parent_path());
            if (i == kDropped) continue;
            const std::string bytes = i == kUnreadable ? std::string("not an image, and never one") : read_text(d + "/" + scan.projections[i].file);
            std::ofstream(to, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
            std::this_thread::sleep_for(std::chrono::milliseconds(40));
        }
    });
    const test::RunResult rf =
        test::run_lungtrack("track " + case_args(d, live + "/geometry.json") + " --follow --timeout-s 20 --out " + out);
    writer.join();
    ASSERT_EQ(rf.exit_status, 0) << rf.output;
    EXPECT_NE(rf.output.find("frame 5 skipped"), std::string::npos) << rf.output;
    EXPECT_NE(rf.output.find("frame 11 skipped"), std::string::npos) << rf.output;
    const std::vector<std::string> a = positions(batch_dir + "/out/track.csv"), b = positions(out + "/track.csv");
    ASSERT_EQ(a.size(), order.size() - 2);
    EXPECT_EQ(without_index(a), without_index(b));
    for (const std::string& row : b) {  // neither skipped frame has a row
        EXPECT_NE(row.rfind("5,", 0), 0u) << row;
        EXPECT_NE(row.rfind("11,", 0), 0u) << row;
    }
    const nlohmann::json s = nlohmann::json::parse(read_text(out + "/summary.json"));
    const auto& f = s["follow"];
    EXPECT_EQ(f["tracked_frames"].get<int>(), int(order.size()) - 2);
    EXPECT_EQ(f["ended"].get<std::string>(), "every planned frame tracked or skipped");
    ASSERT_EQ(f["skipped_frames"].size(), 2u) << f.dump();
    EXPECT_EQ(f["skipped_frames"][0]["index"].get<int>(), 5);
    EXPECT_NE(f["skipped_frames"][0]["reason"].get<std::string>().find("not there yet"), std::string::npos) << f.dump();
    EXPECT_EQ(f["skipped_frames"][1]["index"].get<int>(), 11);
    const std::string why = f["skipped_frames"][1]["reason"].get<std::string>();
    EXPECT_NE(why.find(scan.projections[kUnreadable].file), std::string::npos) << why;
    EXPECT_EQ(why.find("not there yet"), std::string::npos) << why;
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
