// A ComputeBackend over an analytic 2D scene, so the tracker's logic is tested without a CT:
// "DRRs" are the analytic anatomy / tumour images sampled at each view pixel's detector position.
#pragma once
#include <cmath>
#include <functional>
#include <optional>
#include <random>

#include "renderer/scene.h"
#include "tracking/cpu_backend.h"
#include "tracking/ncc.h"

namespace lt::test {

using Field = std::function<double(double c, double r)>;  // value at full-resolution detector pixel (c, r)

// Smooth non-periodic "bony" anatomy: a spine-like band, rib-like bands, a slow gradient.
inline double anatomy(double c, double r) {
    return 2.0 * std::exp(-(c - 100.0) * (c - 100.0) / (2.0 * 14.0 * 14.0)) +
           1.5 * std::pow(std::sin(0.11 * r + 0.015 * c + 0.4), 2) + 0.8 * std::sin(0.045 * c + 0.03 * r) +
           0.004 * c + 0.6 * std::exp(-((c - 170.0) * (c - 170.0) + (r - 60.0) * (r - 60.0)) / (2.0 * 20.0 * 20.0));
}

// Compact smooth bump: the tumour's projection.
inline double bump(double c, double r, double c0, double r0, double radius_px, double amplitude) {
    const double q = ((c - c0) * (c - c0) + (r - r0) * (r - r0)) / (radius_px * radius_px);
    return q < 1.0 ? amplitude * (1.0 - q) * (1.0 - q) : 0.0;
}

// The CPU backend's operations, with analytic "DRRs".
class FakeBackend : public CpuBackend {
public:
    FakeBackend(const CbctGeometry& g, Field tumor_free, Field tumor_only)
        : g_(g), free_(std::move(tumor_free)), only_(std::move(tumor_only)) {}
    std::string name() const override { return "fake"; }
    NccPeak search(const BackendImage& templ, const BackendImage& target, const RectI& cand, double excl,
                   ImageF* map_out = nullptr) override {
        ++searches;
        NccPeak p = CpuBackend::search(templ, target, cand, excl, map_out);
        // Fault injection: a wrong answer where the search of that template would give one.
        const bool window = templ.width == window_size.x && templ.height == window_size.y;
        const bool tumor = templ.width == tumor_size.x && templ.height == tumor_size.y;
        // A full first search (candidates wider than a constrained one's 2 x 10 + 1) that finds a
        // look-alike of the window elsewhere.
        const bool full = window && cand.w > 21;
        const std::optional<glm::dvec2> first = full && full_first_fault ? full_first_fault : first_fault;
        if (p.valid && ((window && first) || (tumor && second_fault))) {
            const glm::dvec2 off = window ? *first : *second_fault;
            const glm::ivec2 io(int(std::lround(off.x)), int(std::lround(off.y)));
            p.x += io.x;
            p.y += io.y;
            p.subpixel += off;
            p.cc = 0.95;          // confidently wrong
            p.second_cc = ambiguous_fault && window ? 0.945 : 0.2;  // ... or wrong with a rival as good
        }
        return p;
    }
    int renders = 0, searches = 0;
    // Offsets (template top-left, target pixels) added to the peaks of the first search (the
    // matching window) or of the second (the full-resolution tumour template) while set.
    std::optional<glm::dvec2> first_fault, second_fault;
    std::optional<glm::dvec2> full_first_fault;  // ... of a full first search only (wins over first_fault)
    Field breathing;  // the planning position's breathing part, when set (DrrMode::Breathing)
    bool ambiguous_fault = false;  // a first-search fault also has a rival as good (the frame is ambiguous)

protected:
    ImageF render(DrrMode mode, const ViewGeometry& view, const RectI& roi) override {
        const double angle_deg = std::atan2(view.u_axis.y, view.u_axis.x) * 180.0 / M_PI;
        const ViewGeometry fine = ViewGeometry::make(g_, angle_deg);
        ImageF out(roi.w, roi.h);
        for (int y = 0; y < roi.h; ++y)
            for (int x = 0; x < roi.w; ++x) {
                glm::dvec2 cr;
                fine.project(view.pixel_to_world(roi.x + x, roi.y + y), cr);
                double v = 0.0;
                // The breathing part (the lungs): none unless a test gives one (then it is part
                // of the tumour-free DRR too).
                const double lungs = breathing ? breathing(cr.x, cr.y) : 0.0;
                if (mode == DrrMode::Breathing) {
                    out.at(x, y) = float(lungs);
                    continue;
                }
                if (mode != DrrMode::TumorOnly) v += free_(cr.x, cr.y) + lungs;
                if (mode != DrrMode::TumorFree) v += only_(cr.x, cr.y);
                out.at(x, y) = float(v);
            }
        ++renders;
        // The tracker renders the tumour template and then, last of the tumour-free DRRs, the
        // matching window at full resolution: the sizes the searches' templates then have.
        if (mode == DrrMode::TumorOnly) tumor_size = {roi.w, roi.h};
        if (mode == DrrMode::TumorFree) window_size = {roi.w, roi.h};
        return out;
    }

private:
    glm::ivec2 tumor_size{-1}, window_size{-1};
    CbctGeometry g_;
    Field free_, only_;
};

// 256 x 256 detector of 0.8 mm, SAD 1000, SID 1536, `n` projections 0.5 degree apart from `start_deg`.
inline CbctGeometry small_geometry(int n, double start_deg = 30.0, double step_deg = 0.5) {
    CbctGeometry g;
    g.detector = DetectorSpec{256, 256, 0.8, 0.8};
    for (int i = 0; i < n; ++i) {
        ProjectionEntry e;
        e.file = "p" + std::to_string(i);
        e.angle_deg = start_deg + step_deg * i;
        g.projections.push_back(e);
    }
    return g;
}

// A scene carrying only what the tracker reads: the grid and the label box / centroid.
inline Scene box_scene(glm::dvec3 centre_mm, int half_vox) {
    Scene s;
    GridGeometry grid;
    grid.size = {128, 128, 128};
    grid.spacing_mm = glm::dvec3(1.0);
    grid.origin_mm = glm::dvec3(-63.5);
    s.full.mu.grid = grid;
    const glm::dvec3 c = grid.world_to_index(centre_mm);
    for (int a = 0; a < 3; ++a) {
        s.tumor_min[a] = int(std::lround(c[a])) - half_vox;
        s.tumor_max[a] = int(std::lround(c[a])) + half_vox;
    }
    s.tumor_centroid_mm = grid.index_to_world(glm::dvec3(s.tumor_min[0] + s.tumor_max[0], s.tumor_min[1] + s.tumor_max[1],
                                                         s.tumor_min[2] + s.tumor_max[2]) * 0.5);
    return s;
}

}  // namespace lt::test
