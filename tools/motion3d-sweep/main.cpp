// lungtrack-motion3d-sweep: the measurement harness behind docs/motion3d.md's tables (run by hand;
// not part of the test suite).
// For each phantom folder P under $LT_MOTION3D_PHANTOMS with P/groundtruth.csv and a track in
// P-track/track.csv, re-estimates the 3D motion from the track's trusted rows with each method
// and measurement-noise prior, and prints the errors against the synth truth:
//   LT_MOTION3D_PHANTOMS=build/phantoms build/tools/motion3d-sweep/lungtrack-motion3d-sweep
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "app/track_motion3d.h"
#include "app/workstation_data.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"

namespace lt {
namespace {

int sweep() {
    const char* root = std::getenv("LT_MOTION3D_PHANTOMS");
    if (!root) {
        std::fprintf(stderr, "lungtrack-motion3d-sweep: set LT_MOTION3D_PHANTOMS to a folder of phantoms\n");
        return 2;
    }
    namespace fs = std::filesystem;
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(root))
        if (fs::is_regular_file(e.path() / "groundtruth.csv") && fs::is_regular_file(e.path().string() + "-track/track.csv"))
            dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    std::printf("%-22s %-20s %5s %5s | %-20s | %-20s | %-20s | %-20s\n", "phantom", "method", "noise", "n",
                "rms lr/ap/si", "mean err", "sd err", "true sd");
    for (const fs::path& d : dirs) {
        const CbctGeometry g = read_geometry_json((d / "geometry.json").string());
        const std::vector<GroundTruthRow> truth = read_groundtruth_csv((d / "groundtruth.csv").string());
        const std::vector<TrackRow> rows = read_track_csv(d.string() + "-track/track.csv");
        std::vector<Motion3dObservation> obs, exact;
        for (const TrackRow& r : rows)
            if ((r.status == "ok" || r.status == "recovered") && r.tracked()) {
                obs.push_back({std::size_t(r.index), r.u_px, r.v_px});
                exact.push_back({std::size_t(r.index), truth[std::size_t(r.index)].u_px, truth[std::size_t(r.index)].v_px});
            }
        // The planned centroid as `track` takes it: the label's mean voxel centre.
        const VolumeF ct = read_ct_hu((d / "ct.mha").string());
        const VolumeU8 label = read_label((d / "tumor.mha").string(), ct.grid);
        glm::dvec3 planned(0.0);
        double count = 0.0;
        for (int k = 0; k < label.grid.size[2]; ++k)
            for (int j = 0; j < label.grid.size[1]; ++j)
                for (int i = 0; i < label.grid.size[0]; ++i)
                    if (label.voxels[label.index(i, j, k)]) planned += label.grid.index_to_world(glm::dvec3(i, j, k)), ++count;
        planned /= count;
        auto row = [&](const char* name, const std::vector<Motion3dObservation>& o, Motion3dOptions opt) {
            const auto t0 = std::chrono::steady_clock::now();
            const Motion3dResult r = estimate_motion3d(g, o, planned, opt);
            const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const Motion3dScore s = score_motion3d(r, truth);
            std::printf("%-22s %-20s %5.2f %5zu | %6.2f %6.2f %6.2f | %6.2f %6.2f %6.2f | %6.2f %6.2f %6.2f | %6.2f %6.2f %6.2f  %s unc %.2f %.2f %.2f  it %d %.2f s\n",
                        d.filename().c_str(), name, opt.measurement_sd_mm, s.frames, s.rms_mm.x, s.rms_mm.y, s.rms_mm.z,
                        s.mean_error_mm.x, s.mean_error_mm.y, s.mean_error_mm.z, s.sd_error_mm.x, s.sd_error_mm.y,
                        s.sd_error_mm.z, s.true_sd_mm.x, s.true_sd_mm.y, s.true_sd_mm.z, to_string(r.status).c_str(),
                        r.mean_uncertainty_mm.x, r.mean_uncertainty_mm.y, r.mean_uncertainty_mm.z, r.iterations, secs);
        };
        for (Motion3dMethod m : {Motion3dMethod::Poulsen, Motion3dMethod::PoulsenSmoothed, Motion3dMethod::IsoPlane}) {
            Motion3dOptions opt;
            opt.method = m;
            row(to_string(m).c_str(), obs, opt);
        }
        for (double noise : {0.0, 0.1, 0.5, 1.0}) {
            Motion3dOptions opt;
            opt.measurement_sd_mm = noise;
            row("poulsen", obs, opt);
        }
        row("poulsen, true 2D", exact, Motion3dOptions{});
    }
    return 0;
}

}  // namespace
}  // namespace lt

int main() {
    try {
        return lt::sweep();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lungtrack-motion3d-sweep: %s\n", e.what());
        return 2;
    }
}
