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

}  // namespace lt
