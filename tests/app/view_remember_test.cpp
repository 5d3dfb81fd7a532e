// `lungtrack view --results DIR` alone: the geometry and the truth come from the summary.json
// "inputs" the results remember; a file changed since is a warning, not a refusal.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/results_inputs.h"
#include "core/geometry.h"
#include "core/volume.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "support/test_support.h"

namespace lt {

TEST(ViewRemember, ResultsFolderAloneOpensTheView) {
    const std::string dir = test::scratch_dir("view_remember");
    VolumeF stack;
    stack.grid.size = {64, 48, 4};
    stack.voxels.assign(stack.grid.voxel_count(), 0.5f);
    write_metaimage(dir + "/proj.mha", stack, MetaElementType::Float, false);
    const CbctGeometry g = test::stack_geometry(64, 48, 4, "proj.mha");
    std::ostringstream csv;
    csv << test::kTrackCsvHeader;
    std::vector<GroundTruthRow> truth;
    for (int k = 0; k < 4; ++k) {
        csv << k << "," << g.projections[std::size_t(k)].angle_deg << ",30,20,0.9,0.8,ok,8,6,40,30,20,16,10,8\n";
        GroundTruthRow t;
        t.index = k;
        t.angle_deg = g.projections[std::size_t(k)].angle_deg;
        t.u_px = k == 1 ? 45 : 30;  // projection 1 off by 15 px: an automatic miss
        t.v_px = 20;
        truth.push_back(t);
    }
    std::ofstream(dir + "/track.csv") << csv.str();
    write_geometry_json(dir + "/geometry.json", g);
    write_groundtruth_csv(dir + "/groundtruth.csv", truth);
    nlohmann::json s;
    s["inputs"] = describe_inputs({{"geometry", dir + "/geometry.json"}, {"groundtruth", dir + "/groundtruth.csv"}});
    std::ofstream(dir + "/summary.json") << s.dump(2);
    std::ofstream(dir + "/script.txt") << "wait_frames 1\nquit\n";
    auto r = test::run_lungtrack_windowed("view --results " + dir + " --width 640 --height 480 --script " + dir + "/script.txt");
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
    // A geometry changed since tracking (here: one more byte) still opens, with a warning line.
    std::ofstream(dir + "/geometry.json", std::ios::app) << "\n";
    r = test::run_lungtrack_windowed("view --results " + dir + " --width 640 --height 480 --script " + dir + "/script.txt");
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("warning: --geometry"), std::string::npos) << r.output;
    // Without a summary there is nothing to remember: --geometry is required, as before.
    std::filesystem::remove(dir + "/summary.json");
    r = test::run_lungtrack_windowed("view --results " + dir + " --script " + dir + "/script.txt");
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find("--geometry"), std::string::npos) << r.output;
}

// The results of a tracked case remember its setup pose: the view that tracks from them poses its
// plan as they did, without registering again (no `setup pose: shift` line), as long as the
// inputs are the ones the results were made from; other inputs get one warning and a new
// registration; a malformed block is an input error naming summary.json.
TEST(ViewRemember, TrackedResultsGiveTheViewTheirSetupPose) {
    const std::string dir = test::scratch_dir("view_remember_pose"), out = dir + "/results";
    auto r = test::run_lungtrack("synth --preset small --seed 1 --projections 24 --setup-rotation-deg 1.5,-1.5,1.5 --out " + dir);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    r = test::run_lungtrack("track --ct " + dir + "/ct.mha --tumor " + dir + "/tumor.mha --geometry " + dir +
                            "/geometry.json --quiet --out " + out);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    const std::string summary_path = out + "/summary.json";
    nlohmann::json s = nlohmann::json::parse(std::ifstream(summary_path));
    ASSERT_TRUE(s["setup_pose"]["applied"].get<bool>()) << s["setup_pose"].dump();
    std::ofstream(dir + "/script.txt") << "wait_frames 1\nquit\n";
    const auto view = [&] {
        return test::run_lungtrack_windowed("view --results " + out + " --width 640 --height 480 --script " + dir + "/script.txt");
    };
    r = view();
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("setup pose: as the results"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("applied,"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("setup pose: shift"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;

    // Another CT than the results' (its recorded digest differs): one warning, registered again.
    nlohmann::json other = s;
    other["inputs"]["ct"]["sha256"] = std::string(64, '0');
    std::ofstream(summary_path) << other.dump(2);
    r = view();
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("its setup pose is for other inputs; registered again"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("setup pose: shift"), std::string::npos) << r.output;

    // A malformed block: exit 2, naming summary.json and the field.
    nlohmann::json bad = s;
    bad["setup_pose"]["shift_mm"] = {"x", 0, 0};
    std::ofstream(summary_path) << bad.dump(2);
    r = view();
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_NE(r.output.find("summary.json"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("shift_mm"), std::string::npos) << r.output;
}

}  // namespace lt
