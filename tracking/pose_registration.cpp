#include "tracking/pose_registration.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <time.h>
#include <limits>

#include "core/errors.h"
#include "renderer/attenuation.h"
#include "renderer/drr_cpu.h"
#include "renderer/volume_downsample.h"
#include "tracking/image_ops.h"
#include "tracking/tracker.h"

namespace lt {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kParams = 6;  // shift x, y, z (mm), rotation x, y, z (deg)
using Params = std::array<double, kParams>;
constexpr int kMinFrames = 4;
// Central-difference steps at the fine level (the coarse level takes twice these): about a
// tenth of a fine DRR voxel, and the rotation that moves anatomy 150 mm from the isocentre as much.
constexpr double kStepShiftMm = 0.4, kStepRotationDeg = 0.15;
// Converged when a step moves less than this (mm, deg).
constexpr double kTinyShiftMm = 0.02, kTinyRotationDeg = 0.01;

// CPU seconds so far: of this thread when the registration runs on it alone (threads 1: exact
// beside a tracker), else of the whole process (its DRR threads included).
double cpu_seconds(int threads) {
    timespec t{};
    if (threads == 1 && clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) == 0) return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
    return double(std::clock()) / CLOCKS_PER_SEC;
}

RigidPose to_pose(const Params& p, const glm::dvec3& iso) {
    RigidPose r;
    r.shift_mm = {p[0], p[1], p[2]};
    r.rotation_deg = {p[3], p[4], p[5]};
    r.isocenter_mm = iso;
    return r;
}

// Smallest power of two b that bins the detector to at most max_px across.
int binning_for(const DetectorSpec& d, int max_px) {
    int b = 1;
    while (std::max(d.cols, d.rows) > max_px * b && b < 64) b *= 2;
    return b;
}

ImageF bin_image(ImageF img, int binning) {
    for (int b = 1; b < binning; b *= 2) img = downsample2(img);
    return img;
}

int block_factor(double spacing_mm, double target_mm) {
    return std::max(1, int(std::lround(target_mm / spacing_mm)));
}

struct Frame {
    ViewGeometry view;
    std::vector<int> mask;      // pixel indices used: interior, outside the tumour's box
    std::vector<float> target;  // the projection's gradients there, zero mean, unit norm
};

struct Level {
    std::vector<Frame> frames;
    std::size_t length = 0;     // sum of the frames' target sizes
};

// [gx, gy] by central differences at the mask pixels, minus their mean, over their norm.
// A flat image gives zeros (correlation 0 with anything).
void normalised_gradient(const ImageF& img, const std::vector<int>& mask, float* out) {
    const int w = img.width;
    double sum = 0.0;
    for (std::size_t m = 0; m < mask.size(); ++m) {
        const int p = mask[m];
        const float gx = 0.5f * (img.px[p + 1] - img.px[p - 1]);
        const float gy = 0.5f * (img.px[p + w] - img.px[p - w]);
        out[2 * m] = gx;
        out[2 * m + 1] = gy;
        sum += double(gx) + double(gy);
    }
    const std::size_t n = 2 * mask.size();
    const double mean = n ? sum / double(n) : 0.0;
    double ss = 0.0;
    for (std::size_t i = 0; i < n; ++i) ss += (out[i] - mean) * (out[i] - mean);
    const double inv = ss > 0.0 ? 1.0 / std::sqrt(ss) : 0.0;
    for (std::size_t i = 0; i < n; ++i) out[i] = float((out[i] - mean) * inv);
}

// The tumour's planned box (world mm, axis-aligned around the label's voxel box), grown by
// margin_mm; empty (lo > hi) for an empty label. Computed once: the label is 50 M voxels.
struct WorldBox {
    glm::dvec3 lo{std::numeric_limits<double>::infinity()}, hi{-std::numeric_limits<double>::infinity()};
    bool empty() const { return !(lo.x <= hi.x); }
};
WorldBox tumor_box(const VolumeU8& label, double margin_mm) {
    const auto& sz = label.grid.size;
    std::array<int, 3> lo{sz[0], sz[1], sz[2]}, hi{-1, -1, -1};
    std::size_t v = 0;
    for (int k = 0; k < sz[2]; ++k)
        for (int j = 0; j < sz[1]; ++j)
            for (int i = 0; i < sz[0]; ++i, ++v)
                if (label.voxels[v]) {
                    lo = {std::min(lo[0], i), std::min(lo[1], j), std::min(lo[2], k)};
                    hi = {std::max(hi[0], i), std::max(hi[1], j), std::max(hi[2], k)};
                }
    WorldBox b;
    if (hi[0] < 0) return b;
    for (int c = 0; c < 8; ++c) {
        glm::dvec3 ijk;
        for (int a = 0; a < 3; ++a) ijk[a] = (c >> a) & 1 ? hi[a] + 0.5 : lo[a] - 0.5;
        const glm::dvec3 w = label.grid.index_to_world(ijk);
        b.lo = glm::min(b.lo, w);
        b.hi = glm::max(b.hi, w);
    }
    b.lo -= glm::dvec3(margin_mm);
    b.hi += glm::dvec3(margin_mm);
    return b;
}

// The detector pixels (of `view`) the tumour's box can cover.
RectI tumor_shadow(const WorldBox& box, const ViewGeometry& view) {
    if (box.empty()) return {};
    const glm::dvec3 wlo = box.lo, whi = box.hi;
    double c0 = std::numeric_limits<double>::infinity(), r0 = c0, c1 = -c0, r1 = -c0;
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 w((c & 1) ? whi.x : wlo.x, (c & 2) ? whi.y : wlo.y, (c & 4) ? whi.z : wlo.z);
        glm::dvec2 cr;
        if (!view.project(w, cr)) return RectI{0, 0, view.cols, view.rows};  // box around the source: all of it
        c0 = std::min(c0, cr.x), c1 = std::max(c1, cr.x), r0 = std::min(r0, cr.y), r1 = std::max(r1, cr.y);
    }
    const int x0 = int(std::floor(c0)), y0 = int(std::floor(r0));
    return RectI{x0, y0, int(std::ceil(c1)) + 1 - x0, int(std::ceil(r1)) + 1 - y0};
}

class Registration {
public:
    Registration(const VolumeF& hu, const VolumeU8& label, const CbctGeometry& g, std::size_t n,
                 const ProjectionLoader& load, const PoseRegistrationOptions& o)
        : iso_(g.isocenter_mm), opts_(o) {
        if (!label.grid.same_grid(hu.grid) || label.voxels.size() != hu.voxels.size())
            throw UsageError("setup registration: the tumour label is not on the CT's grid");
        const auto t0 = Clock::now();
        const std::vector<std::pair<std::size_t, ImageF>> projections = load_frames(g, n, load);
        const auto t1 = Clock::now();
        load_s_ = std::chrono::duration<double>(t1 - t0).count();
        // One block-mean copy of the CT for both levels (a coarser one for the coarse level
        // moved its optimum by up to 1 degree on the realistic phantom).
        const int fxy = block_factor(std::min(hu.grid.spacing_mm.x, hu.grid.spacing_mm.y), o.voxel_mm);
        const int fz = block_factor(hu.grid.spacing_mm.z, o.voxel_mm);
        vol_ = make_mu_volume(hu_volume_to_mu(downsample_mean(hu, fxy, fz)));
        planned_grid_ = vol_.mu.grid;
        const int fine_bin = binning_for(g.detector, o.fine_detector_px);
        const WorldBox box = tumor_box(label, o.tumor_margin_mm);
        levels_[0] = make_level(box, g, projections, 2 * fine_bin);
        levels_[1] = make_level(box, g, projections, fine_bin);
        for (const auto& [i, img] : projections) frames_.push_back(i);
        prepare_s_ = std::chrono::duration<double>(Clock::now() - t1).count();
    }
    double load_s() const { return load_s_; }
    double prepare_s() const { return prepare_s_; }
    const std::array<int, 2>& level_evaluations() const { return level_evaluations_; }

    const std::vector<std::size_t>& frames() const { return frames_; }
    int evaluations() const { return evaluations_; }

    // 1 - mean gradient correlation at level l for pose p.
    double cost(int l, const Params& p) { return cost_of(l, render(l, p)); }

    // Gauss-Newton / Levenberg-Marquardt from p at level l.
    Params optimise(int l, Params p) {
        const double scale = l == 0 ? 2.0 : 1.0;
        const Params h{kStepShiftMm * scale, kStepShiftMm * scale, kStepShiftMm * scale,
                       kStepRotationDeg * scale, kStepRotationDeg * scale, kStepRotationDeg * scale};
        std::vector<float> model = render(l, p);
        if (model.empty()) return p;  // no view kept anything outside the tumour's shadow
        double c = cost_of(l, model);
        double lambda = 1e-3;
        const std::vector<float>& target = target_of(l);
        for (int it = 0; it < opts_.iterations_per_level; ++it) {
            std::vector<float> w;
            const double cscale = robust_weights(model, target, w);
            if (cscale > 0.0) c = robust_cost(model, target, cscale);
            const auto objective = [&](const std::vector<float>& m) {
                return cscale > 0.0 ? robust_cost(m, target, cscale) : cost_of(l, m);
            };
            std::array<std::array<double, kParams>, kParams> H{};
            std::array<double, kParams> grad{};
            normal_equations(jacobian(l, p, h), w, model, target, H, grad);
            bool accepted = false;
            Params step{};
            for (int tries = 0; tries < 5 && !accepted; ++tries) {
                auto A = H;
                for (int a = 0; a < kParams; ++a) A[a][a] += lambda * std::max(H[a][a], 1e-12);
                std::array<double, kParams> rhs;
                for (int a = 0; a < kParams; ++a) rhs[a] = -grad[a];
                if (!solve(A, rhs)) {
                    lambda *= 8.0;
                    continue;
                }
                Params q = p;
                for (int a = 0; a < kParams; ++a) q[a] += rhs[a], step[a] = rhs[a];
                std::vector<float> mq = render(l, q);
                const double cq = objective(mq);
                if (cq < c) {
                    p = q;
                    model = std::move(mq);
                    c = cq;
                    lambda = std::max(lambda * 0.25, 1e-6);
                    accepted = true;
                    // The linearised gradient images under-reach far from the optimum: go on
                    // along the step while that keeps lowering the cost.
                    for (int ext = 0; ext < opts_.max_extrapolations; ++ext) {
                        Params e = p;
                        for (int a = 0; a < kParams; ++a) e[a] += step[a];
                        std::vector<float> me = render(l, e);
                        const double ce = objective(me);
                        if (!(ce < c)) break;
                        p = e;
                        model = std::move(me);
                        c = ce;
                        for (int a = 0; a < kParams; ++a) step[a] *= 2.0;
                    }
                } else {
                    lambda *= 8.0;
                }
            }
            if (!accepted) break;
            const double ds = std::sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
            const double dr = std::max({std::abs(step[3]), std::abs(step[4]), std::abs(step[5])});
            if (ds < kTinyShiftMm && dr < kTinyRotationDeg) break;
        }
        return p;
    }

private:
    // Robust (Cauchy) weights from this iteration's residuals into w, and their scale (0: off,
    // all weights 1): edges that breathe or were not in the plan disagree by far more than the
    // noise and count less.
    double robust_weights(const std::vector<float>& model, const std::vector<float>& target,
                          std::vector<float>& w) const {
        w.assign(model.size(), 1.0f);
        if (!(opts_.robust_scale > 0.0)) return 0.0;
        std::vector<float> ar(model.size());
        for (std::size_t i = 0; i < model.size(); ++i) ar[i] = std::abs(model[i] - target[i]);
        std::nth_element(ar.begin(), ar.begin() + ar.size() / 2, ar.end());
        const double cscale = opts_.robust_scale * 1.4826 * ar[ar.size() / 2];
        if (cscale > 0.0) {
            for (std::size_t i = 0; i < model.size(); ++i) {
                const double u = (model[i] - target[i]) / cscale;
                w[i] = float(1.0 / (1.0 + u * u));
            }
        }
        return cscale;
    }

    // Central differences of the rendered model along each parameter, steps h.
    std::array<std::vector<float>, kParams> jacobian(int l, const Params& p, const Params& h) {
        std::array<std::vector<float>, kParams> jac;
        for (int k = 0; k < kParams; ++k) {
            Params a = p, b = p;
            a[k] += h[k];
            b[k] -= h[k];
            const std::vector<float> ma = render(l, a), mb = render(l, b);
            jac[k].resize(ma.size());
            for (std::size_t i = 0; i < ma.size(); ++i) jac[k][i] = float((ma[i] - mb[i]) / (2.0 * h[k]));
        }
        return jac;
    }

    // The weighted Gauss-Newton system J^T W J, J^T W r.
    static void normal_equations(const std::array<std::vector<float>, kParams>& jac, const std::vector<float>& w,
                                 const std::vector<float>& model, const std::vector<float>& target,
                                 std::array<std::array<double, kParams>, kParams>& H, std::array<double, kParams>& grad) {
        for (int a = 0; a < kParams; ++a) {
            for (int b = a; b < kParams; ++b) {
                double s = 0.0;
                for (std::size_t i = 0; i < model.size(); ++i) s += double(w[i]) * jac[a][i] * jac[b][i];
                H[a][b] = H[b][a] = s;
            }
            double s = 0.0;
            for (std::size_t i = 0; i < model.size(); ++i) s += double(w[i]) * jac[a][i] * (model[i] - target[i]);
            grad[a] = s;
        }
    }

    // Frames spread over the series by index (angles may run either way and wrap); a missing
    // or unreadable one is replaced by the next readable index of its stretch.
    std::vector<std::pair<std::size_t, ImageF>> load_frames(const CbctGeometry& g, std::size_t n,
                                                            const ProjectionLoader& load) const {
        std::vector<std::pair<std::size_t, ImageF>> out;
        n = std::min(n, g.projections.size());
        const std::size_t k = std::min<std::size_t>(n, std::size_t(std::max(0, opts_.frames)));
        for (std::size_t j = 0; j < k; ++j) {
            const std::size_t b = j * n / k, e = (j + 1) * n / k, mid = (b + e) / 2;
            for (std::size_t t = 0; t < e - b; ++t) {
                const std::size_t i = b + (mid - b + t) % (e - b);
                try {
                    out.emplace_back(i, load(i));
                    break;
                } catch (const InputError&) {
                    // unreadable: try the next index of this stretch
                }
            }
        }
        return out;
    }

    Level make_level(const WorldBox& box, const CbctGeometry& g,
                     const std::vector<std::pair<std::size_t, ImageF>>& projections, int binning) const {
        Level L;
        for (const auto& [i, full] : projections) {
            Frame f;
            f.view = binned_view(ViewGeometry::make(g, i), binning);
            const ImageF img = bin_image(full, binning);
            if (img.width != f.view.cols || img.height != f.view.rows) continue;
            const RectI shadow = tumor_shadow(box, f.view);
            for (int y = 1; y + 1 < img.height; ++y)
                for (int x = 1; x + 1 < img.width; ++x)
                    if (!shadow.contains_point(x, y)) f.mask.push_back(y * img.width + x);
            if (f.mask.size() < 64) continue;  // nothing but tumour on this view
            f.target.resize(2 * f.mask.size());
            normalised_gradient(img, f.mask, f.target.data());
            L.length += f.target.size();
            L.frames.push_back(std::move(f));
        }
        return L;
    }

    const std::vector<float>& target_of(int l) {
        std::vector<float>& t = target_[l];
        if (t.empty())
            for (const Frame& f : levels_[l].frames) t.insert(t.end(), f.target.begin(), f.target.end());
        return t;
    }

    std::vector<float> render(int l, const Params& p) {
        const Level& L = levels_[l];
        vol_.mu.grid = posed_grid(planned_grid_, to_pose(p, iso_));
        std::vector<float> out(L.length);
        std::size_t at = 0;
        DrrOptions d;
        d.method = DrrMethod::Exact;
        d.threads = opts_.threads;
        for (const Frame& f : L.frames) {
            const ImageF drr = render_drr_cpu(vol_, f.view, d);
            normalised_gradient(drr, f.mask, out.data() + at);
            at += f.target.size();
        }
        vol_.mu.grid = planned_grid_;
        ++evaluations_;
        ++level_evaluations_[l];
        return out;
    }

    static double robust_cost(const std::vector<float>& m, const std::vector<float>& t, double c) {
        double s = 0.0;
        for (std::size_t i = 0; i < t.size(); ++i) {
            const double u = (m[i] - t[i]) / c;
            s += std::log1p(u * u);
        }
        return s;
    }

    // Each frame's residual has squared norm 2 - 2·correlation: the sum over 2·frames is
    // 1 - mean correlation.
    double cost_of(int l, const std::vector<float>& model) {
        const std::vector<float>& t = target_of(l);
        double s = 0.0;
        for (std::size_t i = 0; i < t.size(); ++i) s += double(model[i] - t[i]) * (model[i] - t[i]);
        const std::size_t nf = levels_[l].frames.size();
        return nf ? s / (2.0 * double(nf)) : 1.0;
    }

    // Gaussian elimination with partial pivoting; false when singular.
    static bool solve(std::array<std::array<double, kParams>, kParams> A, std::array<double, kParams>& b) {
        for (int c = 0; c < kParams; ++c) {
            int piv = c;
            for (int r = c + 1; r < kParams; ++r)
                if (std::abs(A[r][c]) > std::abs(A[piv][c])) piv = r;
            if (!(std::abs(A[piv][c]) > 1e-300)) return false;
            std::swap(A[c], A[piv]);
            std::swap(b[c], b[piv]);
            for (int r = c + 1; r < kParams; ++r) {
                const double f = A[r][c] / A[c][c];
                for (int k = c; k < kParams; ++k) A[r][k] -= f * A[c][k];
                b[r] -= f * b[c];
            }
        }
        for (int c = kParams - 1; c >= 0; --c) {
            double s = b[c];
            for (int k = c + 1; k < kParams; ++k) s -= A[c][k] * b[k];
            b[c] = s / A[c][c];
        }
        return std::all_of(b.begin(), b.end(), [](double v) { return std::isfinite(v); });
    }

    glm::dvec3 iso_;
    PoseRegistrationOptions opts_;
    MuVolume vol_;               // block-mean CT; its grid is moved to each pose in turn
    GridGeometry planned_grid_;
    std::array<Level, 2> levels_;
    std::array<std::vector<float>, 2> target_;
    std::vector<std::size_t> frames_;
    int evaluations_ = 0;
    std::array<int, 2> level_evaluations_{0, 0};
    double load_s_ = 0.0, prepare_s_ = 0.0;
};

}  // namespace

PoseRegistration register_setup_pose(const VolumeF& hu, const VolumeU8& label, const CbctGeometry& geometry,
                                     std::size_t projections, const ProjectionLoader& load,
                                     const PoseRegistrationOptions& opts) {
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds(opts.threads);
    PoseRegistration out;
    out.pose.isocenter_mm = geometry.isocenter_mm;
    Registration reg(hu, label, geometry, projections, load, opts);
    out.frames = reg.frames();
    const Params identity{};
    if (out.frames.size() < std::size_t(kMinFrames)) {
        out.note = "fewer than " + std::to_string(kMinFrames) + " usable projections";
    } else {
        out.cost_identity = reg.cost(1, identity);
        const Params coarse = reg.optimise(0, identity);
        const Params fine = reg.optimise(1, coarse);
        out.cost_final = reg.cost(1, fine);
        const RigidPose pose = to_pose(fine, geometry.isocenter_mm);
        const bool plausible = glm::length(pose.shift_mm) <= opts.max_shift_mm &&
                               std::abs(fine[3]) <= opts.max_rotation_deg && std::abs(fine[4]) <= opts.max_rotation_deg &&
                               std::abs(fine[5]) <= opts.max_rotation_deg;
        if (!(out.cost_final < out.cost_identity)) {
            out.note = "no pose improves on the plan's";
            out.cost_final = out.cost_identity;
        } else if (!plausible) {
            out.note = "the best pose is no plausible setup error";
            out.cost_final = out.cost_identity;
        } else {
            out.pose = pose;
            out.applied = true;
        }
    }
    out.evaluations = reg.evaluations();
    out.level_evaluations = reg.level_evaluations();
    out.load_s = reg.load_s();
    out.prepare_s = reg.prepare_s();
    out.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    out.cpu_s = cpu_seconds(opts.threads) - c0;
    return out;
}

void apply_setup_pose(const RigidPose& pose, VolumeF& ct, VolumeU8& label) {
    ct.grid = posed_grid(ct.grid, pose);
    label.grid = posed_grid(label.grid, pose);
}

double setup_pose_cost(const VolumeF& hu, const VolumeU8& label, const CbctGeometry& geometry,
                       std::size_t projections, const ProjectionLoader& load, const RigidPose& pose,
                       const PoseRegistrationOptions& opts) {
    Registration reg(hu, label, geometry, projections, load, opts);
    const glm::dvec3 d = pose.isocenter_mm - geometry.isocenter_mm;
    if (glm::length(d) > 1e-9) throw UsageError("setup_pose_cost: the pose must be about the geometry's isocentre");
    return reg.cost(1, Params{pose.shift_mm.x, pose.shift_mm.y, pose.shift_mm.z, pose.rotation_deg.x,
                              pose.rotation_deg.y, pose.rotation_deg.z});
}

}  // namespace lt
