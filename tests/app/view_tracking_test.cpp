// `lungtrack view` with the same inputs as `track`: the background tracker fills the view and
// leaves the same results as `lungtrack track`; re-running from a projection restarts there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "app/track_csv.h"
#include "app/workstation_data.h"
#include "io/geometry_json.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "renderer/scene.h"
#include "support/test_support.h"
#include "tracking/cpu_backend.h"
#include "tracking/pose_registration.h"
#include "tracking/tracker.h"

namespace lt {
namespace {

std::string file_text(const std::string& path) {
    std::ostringstream o;
    o << std::ifstream(path).rdbuf();
    return o.str();
}

class ViewTracking : public ::testing::Test {
public:
    // A phantom per test (not per suite): ctest runs each test in its own process, in parallel.
    void SetUp() override {
        phantom_ = test::scratch_dir(std::string("view_tracking_phantom_") +
                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
        const auto r = test::run_lungtrack("synth --out " + phantom_ + " --preset small");
        ASSERT_EQ(r.exit_status, 0) << r.output;
    }
    std::string inputs() const {
        return "--ct " + phantom_ + "/ct.mha --tumor " + phantom_ + "/tumor.mha --geometry " + phantom_ + "/geometry.json";
    }
    static test::RunResult view(const std::string& args) { return test::run_lungtrack_windowed("view " + args); }
    static std::string script(const std::string& dir, const std::string& text) {
        std::ofstream(dir + "/script.txt") << text;
        return dir + "/script.txt";
    }
    std::string phantom_;
};

// Runs the view with the tracker on `backend` and compares its track.csv with the CPU tracker
// run here in order: exactly (CPU) or within `tol_px` (GL: the window's context computes).
void expect_view_tracks_like_cpu(ViewTracking& t, const std::string& backend, double tol_px) {
    const std::string out = test::scratch_dir("view_tracking_bg_" + backend);
    const auto r = t.view(t.inputs() + " --backend " + backend + " --out " + out + " --width 900 --height 700 --script " +
                          ViewTracking::script(out, "wait_tracking\nkey HOME\nkey E\nwait_frames 1\n"));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("tracked 72 projections (from 0)"), std::string::npos) << r.output;
    const auto rows = read_track_csv(out + "/track.csv");
    // The view tracked every projection: its track.csv has every column `track` writes.
    std::string header;
    std::getline(std::ifstream(out + "/track.csv"), header);
    EXPECT_NE(header.find(",window_choice,window_score,full_search,second_peak_first,anatomy_dx_px"), std::string::npos)
        << header;
    // The export of projection 0 holds the tracker's float images; the DRR window has the
    // matching window's size.
    ASSERT_TRUE(std::filesystem::exists(out + "/export/0000_drr_window.exr")) << r.output;
    const ImageF drr = read_image_file(out + "/export/0000_drr_window.exr");
    EXPECT_EQ(drr.width, rows[0].first.w);
    EXPECT_EQ(drr.height, rows[0].first.h);
    for (const char* f : {"intensified", "ncc_first", "ncc_second"})
        EXPECT_TRUE(std::filesystem::exists(out + "/export/0000_" + f + ".exr")) << f;

    // The reference: the same tracker with the same (default) options, run here in order.
    const CbctGeometry g = read_geometry_json(t.phantom_ + "/geometry.json");
    VolumeF ct = read_ct_hu(t.phantom_ + "/ct.mha");
    VolumeU8 label = read_label(t.phantom_ + "/tumor.mha", ct.grid);
    // As track and view do first (--register-pose auto): the CT posed by the setup registration.
    const PoseRegistration pose = register_setup_pose(ct, label, g, g.projections.size(),
                                                      [&](std::size_t i) { return load_projection(g, i); });
    if (pose.applied) apply_setup_pose(pose.pose, ct, label);
    const Scene scene = make_scene(ct, label);
    CpuBackendOptions o;
    o.drr.method = default_tracking_drr_method(ct.grid);  // what track and view choose
    CpuBackend cpu(scene, o);
    Tracker tracker(cpu, scene, g);
    ASSERT_EQ(rows.size(), g.projections.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const TrackResult ref = tracker.track(i, load_projection(g, i));
        EXPECT_EQ(rows[i].index, int(i));
        EXPECT_EQ(rows[i].status, track_status_name(ref.status)) << i;
        if (tol_px == 0.0) {
            EXPECT_EQ(rows[i].first, ref.first) << i;
            EXPECT_EQ(rows[i].second, ref.second) << i;
        }
        // track.csv holds 4 decimals.
        const double tol = std::max(tol_px, 5.1e-5);
        if (!(std::fabs(rows[i].u_px - ref.u_px) <= tol && std::fabs(rows[i].v_px - ref.v_px) <= tol))
            ADD_FAILURE() << "row " << i << ": " << rows[i].u_px << "," << rows[i].v_px << " vs " << ref.u_px << ","
                          << ref.v_px;
    }
}

TEST_F(ViewTracking, BackgroundCpuRunMatchesASequentialTracker) { expect_view_tracks_like_cpu(*this, "cpu", 0.0); }

TEST_F(ViewTracking, GlRunInTheWindowContextAgreesWithTheCpuTracker) {
    expect_view_tracks_like_cpu(*this, "gl", 0.25);
}

// One writer: the view's tracker (CPU thread) leaves byte for byte the track.csv of `track`,
// truth and error columns included.
TEST_F(ViewTracking, CpuViewWritesTheTrackCsvOfTrack) {
    const std::string out = test::scratch_dir("view_tracking_csv_view"), ref = test::scratch_dir("view_tracking_csv_track");
    const std::string gt = " --groundtruth " + phantom_ + "/groundtruth.csv";
    const auto v = view(inputs() + gt + " --backend cpu --out " + out + " --script " + script(out, "wait_tracking\n"));
    ASSERT_EQ(v.exit_status, 0) << v.output;
    const auto t = test::run_lungtrack("track " + inputs() + gt + " --out " + ref + " --quiet");
    ASSERT_EQ(t.exit_status, 0) << t.output;
    const std::string a = file_text(out + "/track.csv"), b = file_text(ref + "/track.csv");
    EXPECT_NE(a.find(",truth_u_px,truth_v_px,error_mm\n"), std::string::npos);
    EXPECT_EQ(a, b);
}

// `view --follow` (issue #15): a scan replayed into a folder while the view follows it leaves the
// track.csv the batch `track` writes.
TEST_F(ViewTracking, FollowShowsAReplayedScanAsItIsWritten) {
    const std::string out = test::scratch_dir("view_tracking_follow"), ref = test::scratch_dir("view_tracking_follow_ref");
    const std::string live = out + "/scan";
    test::RunResult replay;
    std::thread writer([&] { replay = test::run_lungtrack("replay --from " + phantom_ + " --to " + live + " --fps 60 --quiet"); });
    const auto v = view("--ct " + phantom_ + "/ct.mha --tumor " + phantom_ + "/tumor.mha --geometry " + live +
                        "/geometry.json --follow --timeout-s 30 --backend cpu --out " + out + " --script " +
                        script(out, "wait_tracking\n"));
    writer.join();
    ASSERT_EQ(replay.exit_status, 0) << replay.output;
    ASSERT_EQ(v.exit_status, 0) << v.output;
    EXPECT_NE(v.output.find("tracked 72 projections (from 0)"), std::string::npos) << v.output;
    // Following registers no setup pose (the frames are not there yet): neither does the reference.
    const auto t = test::run_lungtrack("track " + inputs() + " --register-pose off --out " + ref + " --quiet");
    ASSERT_EQ(t.exit_status, 0) << t.output;
    EXPECT_EQ(file_text(out + "/track.csv"), file_text(ref + "/track.csv"));
    const auto bad = view("--geometry " + live + "/geometry.json --follow --out " + out + "/none");
    EXPECT_EQ(bad.exit_status, 2) << bad.output;
    EXPECT_NE(bad.output.find("give --ct and --tumor"), std::string::npos) << bad.output;
}

// A scan whose frame 30 the scanner dropped, followed by the view: it goes on without it once the
// later frames are there and says so (before, it waited on frame 30 until the timeout stopped it).
TEST_F(ViewTracking, FollowGoesOnWithoutADroppedFrame) {
    const std::string out = test::scratch_dir("view_tracking_drop"), live = out + "/scan";
    const CbctGeometry g = read_geometry_json(phantom_ + "/geometry.json");
    std::filesystem::create_directories(live);
    write_geometry_json(live + "/geometry.json", g);
    std::thread writer([&] {
        for (std::size_t i = 0; i < g.projections.size(); ++i) {
            if (i == 30) continue;
            const std::filesystem::path to = std::filesystem::path(live) / g.projections[i].file;
            std::filesystem::create_directories(to.parent_path());
            std::filesystem::copy_file(std::filesystem::path(phantom_) / g.projections[i].file, to);
            std::this_thread::sleep_for(std::chrono::milliseconds(15));
        }
    });
    const auto v = view("--ct " + phantom_ + "/ct.mha --tumor " + phantom_ + "/tumor.mha --geometry " + live +
                        "/geometry.json --follow --timeout-s 30 --backend cpu --out " + out + " --script " +
                        script(out, "wait_tracking\n"));
    writer.join();
    ASSERT_EQ(v.exit_status, 0) << v.output;
    EXPECT_NE(v.output.find("tracked 71 projections (from 0)"), std::string::npos) << v.output;
    EXPECT_NE(v.output.find("frame 30 skipped"), std::string::npos) << v.output;
    // The view's track.csv is the one `track --follow` writes of the same scan: no row for the
    // dropped frame (before, the view kept it as "pending"), every column of the others.
    const std::vector<TrackRow> rows = read_track_csv(out + "/track.csv");
    ASSERT_EQ(rows.size(), 71u);
    for (const TrackRow& r : rows) {
        EXPECT_NE(r.index, 30);
        EXPECT_NE(r.status, "pending") << r.index;
    }
    const std::string ref = test::scratch_dir("view_tracking_drop_track");
    const auto t = test::run_lungtrack("track --ct " + phantom_ + "/ct.mha --tumor " + phantom_ + "/tumor.mha --geometry " +
                                       live + "/geometry.json --follow --timeout-s 30 --backend cpu --out " + ref + " --quiet");
    ASSERT_EQ(t.exit_status, 0) << t.output;
    EXPECT_EQ(file_text(out + "/track.csv"), file_text(ref + "/track.csv"));
}

TEST_F(ViewTracking, RetrackFromAProjectionRestartsThere) {
    const std::string out = test::scratch_dir("view_tracking_rerun");
    const auto r = view(inputs() + " --out " + out + " --window-scale 2.5 --search-radius-px 6 --script " +
                        script(out, "wait_tracking\nkey HOME\nkey PAGEDOWN\nkey PAGEDOWN\nkey R\nwait_tracking\n"));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("re-tracking from projection 20 (window scale 2.50, search radius 6 px)"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("tracked 52 projections (from 20)"), std::string::npos) << r.output;
    const auto rows = read_track_csv(out + "/track.csv");
    ASSERT_EQ(rows.size(), 72u);
    for (const auto& row : rows) EXPECT_FALSE(row.pending()) << row.index;
}

TEST_F(ViewTracking, MissingResultsWithoutTrackerInputsIsAnInputError) {
    const std::string out = test::scratch_dir("view_tracking_none");
    const auto r = view("--geometry " + phantom_ + "/geometry.json --results " + out + " --script " + script(out, "quit\n"));
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_NE(r.output.find("track.csv: missing"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace lt
