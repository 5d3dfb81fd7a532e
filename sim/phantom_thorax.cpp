#include "sim/phantom_thorax.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/errors.h"
#include "core/parallel.h"
#include "sim/rng.h"

namespace lt::sim {
namespace {

using glm::dvec3;
constexpr double kPi = 3.14159265358979323846;

// Body landmarks (mm, LPS: +x left, +y posterior, +z superior). The couch top is at y = 128.
constexpr double kCouchTopY = 128.0;
constexpr double kWallCy = 5.0, kWallA = 146.0, kWallB = 92.0;  // inner thoracic wall (pleura)
constexpr double kSpineY = 45.0;                                // vertebral body centre
constexpr double kCanalY = 76.0;
constexpr double kZMin = -400.0, kZMax = 400.0;                  // "infinite" along the body

struct Layer {
    SolidPtr solid;
    Material material;
};

Material lung_material(std::uint64_t seed) {
    return [seed](const dvec3& p) {
        // Parenchymal variation: coarse and fine noise plus the gravity-dependent
        // density gradient of a supine patient (posterior lung denser).
        return -845.0 + 40.0 * value_noise(seed + 11, p.x, p.y, p.z, 20.0) +
               20.0 * value_noise(seed + 12, p.x, p.y, p.z, 6.0) + 45.0 * (p.y - kWallCy) / 88.0;
    };
}

Material marrow_material(std::uint64_t seed) {
    return [seed](const dvec3& p) { return 230.0 + 60.0 * value_noise(seed + 21, p.x, p.y, p.z, 3.0); };
}

Material muscle_material(std::uint64_t seed) {
    return [seed](const dvec3& p) { return 45.0 + 8.0 * value_noise(seed + 31, p.x, p.y, p.z, 10.0); };
}

dvec3 any_perpendicular(const dvec3& d) {
    const dvec3 a = std::abs(d.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
    return glm::normalize(glm::cross(d, a));
}

dvec3 rotate_about(const dvec3& v, const dvec3& axis, double angle) {
    // Rodrigues' formula.
    return v * std::cos(angle) + glm::cross(axis, v) * std::sin(angle) +
           axis * glm::dot(axis, v) * (1.0 - std::cos(angle));
}

// A branching pulmonary vessel tree from the hilum, kept inside its lung.
void vessel_tree(std::vector<Layer>& out, const SolidPtr& lung, dvec3 root, dvec3 dir, Rng& rng) {
    struct Seg {
        dvec3 start, dir;
        double length, radius;
        int generation;
    };
    std::vector<Seg> stack{{root, glm::normalize(dir), 32.0, 6.0, 0}};
    const Material blood = constant_hu(40.0);
    while (!stack.empty()) {
        Seg s = stack.back();
        stack.pop_back();
        dvec3 end = s.start + s.dir * s.length;
        // Shorten until the end lies inside the lung (pleura is not crossed).
        int tries = 0;
        while (lung->field(end) > -s.radius && tries < 4) {
            s.length *= 0.6;
            end = s.start + s.dir * s.length;
            ++tries;
        }
        if (tries == 4) continue;
        out.push_back({intersect(capsule(s.start, end, s.radius), lung), blood});
        if (s.generation >= 7 || s.radius < 0.9) continue;
        const dvec3 perp = any_perpendicular(s.dir);
        const dvec3 axis = rotate_about(perp, s.dir, rng.uniform(0.0, 2.0 * kPi));
        for (int c = 0; c < 2; ++c) {
            const double angle = (c == 0 ? 1.0 : -1.0) * rng.uniform(0.35, 0.7);
            stack.push_back({end, glm::normalize(rotate_about(s.dir, axis, angle)), s.length * rng.uniform(0.7, 0.9),
                             s.radius * rng.uniform(0.66, 0.78), s.generation + 1});
        }
    }
}

void add_spine(std::vector<Layer>& out, std::uint64_t seed) {
    const Material cortical = constant_hu(750.0), disc = constant_hu(90.0), arch = constant_hu(650.0);
    const double level_mm = 24.5, body_h = 19.0;
    for (double zc = 150.0 + 3 * level_mm; zc > kZMin + 50.0; zc -= level_mm) {
        // Vertebrae grow inferiorly (cervical -> lumbar).
        const double a = std::clamp(20.0 + 0.035 * (150.0 - zc), 16.0, 28.0), b = 0.78 * a;
        out.push_back({elliptic_cylinder_z(0, kSpineY, a, b, zc - body_h / 2, zc + body_h / 2), cortical});
        out.push_back({elliptic_cylinder_z(0, kSpineY, a - 1.8, b - 1.8, zc - body_h / 2 + 1.5, zc + body_h / 2 - 1.5),
                       marrow_material(seed)});
        out.push_back({elliptic_cylinder_z(0, kSpineY, a, b, zc + body_h / 2, zc + level_mm - body_h / 2), disc});
        // Posterior elements: neural arch, spinous and transverse processes.
        out.push_back({elliptic_cylinder_z(0, kCanalY, 14.0, 13.0, zc - 7.0, zc + 7.0), arch});
        out.push_back({capsule({0, 86, zc}, {0, 108, zc - 14}, 4.5), arch});
        for (double side : {-1.0, 1.0}) out.push_back({capsule({9 * side, 72, zc}, {32 * side, 74, zc + 2}, 4.5), arch});
    }
    out.push_back({elliptic_cylinder_z(0, kCanalY, 9.0, 8.0, kZMin, kZMax), constant_hu(20.0)});  // cord + CSF
}

void add_ribs(std::vector<Layer>& out, std::uint64_t seed) {
    const std::array<double, 12> scale{0.55, 0.72, 0.83, 0.9, 0.95, 0.98, 1.0, 1.0, 1.0, 0.98, 0.96, 0.94};
    const Material cortical = constant_hu(850.0), cartilage = constant_hu(150.0);
    for (int k = 0; k < 12; ++k) {
        const double z_post = 150.0 - k * 24.5;
        const double s = scale[k], a = 152.0 * s, b = 97.0 * (0.7 + 0.3 * s);
        const double phi0 = 0.35, phi_end = k < 7 ? 2.85 : (k < 10 ? 2.45 : 1.75);
        const double drop = k < 2 ? 35.0 : 65.0;  // ribs slope down anteriorly
        for (double side : {-1.0, 1.0}) {
            std::vector<dvec3> pts{{32 * side, 72, z_post}};
            const int n = 12;
            for (int i = 0; i <= n; ++i) {
                const double phi = phi0 + (phi_end - phi0) * i / n;
                const double u = (phi - phi0) / (2.85 - phi0);
                pts.push_back({side * a * std::sin(phi), kWallCy + b * std::cos(phi), z_post - drop * std::pow(u, 1.3)});
            }
            for (std::size_t i = 0; i + 1 < pts.size(); ++i)
                out.push_back({capsule(pts[i], pts[i + 1], 5.2), cortical});
            for (std::size_t i = 0; i + 1 < pts.size(); ++i)
                out.push_back({capsule(pts[i], pts[i + 1], 3.2), marrow_material(seed)});
            if (k < 7) out.push_back({capsule(pts.back(), {side * 14, -90, pts.back().z + 6}, 4.5), cartilage});
        }
    }
}

// Bounds, volume centroid and volume of the union (no closed form: a fine grid).
void measure_tumor(Tumor& t) {
    t.bounds = {dvec3(1e30), dvec3(-1e30)};
    for (const auto& s : t.spheres) {
        t.bounds.lo = glm::min(t.bounds.lo, s.centre_mm - s.radius_mm);
        t.bounds.hi = glm::max(t.bounds.hi, s.centre_mm + s.radius_mm);
    }
    const int n = 160;
    const dvec3 step = (t.bounds.hi - t.bounds.lo) / double(n);
    dvec3 sum(0.0);
    double count = 0.0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const dvec3 p = t.bounds.lo + (dvec3(i, j, k) + 0.5) * step;
                if (t.inside(p)) {
                    sum += p;
                    count += 1.0;
                }
            }
    t.centroid_mm = sum / count;
    t.volume_mm3 = count * step.x * step.y * step.z;
}

}  // namespace

glm::dvec3 lobe_centre_mm(const std::string& lobe) {
    if (lobe == "rul") return {-65, -5, 75};
    if (lobe == "rml") return {-60, -45, 5};
    if (lobe == "rll") return {-75, 35, -25};
    if (lobe == "lul") return {70, -5, 75};
    if (lobe == "lll") return {75, 35, -25};
    if (lobe == "near-spine") return {-38, 48, 0};
    throw UsageError("unknown tumour lobe '" + lobe + "' (expected rul, rml, rll, lul, lll or near-spine)");
}

bool Tumor::inside(const glm::dvec3& p) const {
    for (const auto& s : spheres)
        if (glm::dot(p - s.centre_mm, p - s.centre_mm) < s.radius_mm * s.radius_mm) return true;
    return false;
}

double Tumor::chord_mm(const glm::dvec3& from, const glm::dvec3& dir, double t_max) const {
    std::array<std::pair<double, double>, 16> iv;
    std::size_t n = 0;
    for (const auto& s : spheres) {
        const dvec3 oc = from - s.centre_mm;
        const double bq = glm::dot(oc, dir), c = glm::dot(oc, oc) - s.radius_mm * s.radius_mm;
        const double disc = bq * bq - c;
        if (disc <= 0.0) continue;
        const double h = std::sqrt(disc);
        const double t0 = std::max(0.0, -bq - h), t1 = std::min(t_max, -bq + h);
        if (t1 > t0 && n < iv.size()) iv[n++] = {t0, t1};
    }
    std::sort(iv.begin(), iv.begin() + n);
    double total = 0.0, cur0 = 0.0, cur1 = -1.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (iv[i].first > cur1) {
            if (cur1 > cur0) total += cur1 - cur0;
            cur0 = iv[i].first;
            cur1 = iv[i].second;
        } else {
            cur1 = std::max(cur1, iv[i].second);
        }
    }
    if (cur1 > cur0) total += cur1 - cur0;
    return total;
}

Tumor make_tumor(const glm::dvec3& centre, double diameter_mm, double hu, std::uint64_t seed) {
    Tumor t;
    t.hu = hu;
    Rng rng(hash_combine(seed, 0x7u));
    t.spheres.push_back({centre, 0.4 * diameter_mm});
    for (int i = 0; i < 4; ++i) {
        const double r = diameter_mm * rng.uniform(0.22, 0.3);
        // Uniform direction on the sphere.
        const double zc = rng.uniform(-1.0, 1.0), ph = rng.uniform(0.0, 2.0 * kPi);
        const dvec3 d(std::sqrt(1 - zc * zc) * std::cos(ph), std::sqrt(1 - zc * zc) * std::sin(ph), zc);
        t.spheres.push_back({centre + d * (0.5 * diameter_mm - r), r});
    }
    measure_tumor(t);
    return t;
}

Tumor changed_tumor(const Tumor& planned, double volume_factor, double reshape, std::uint64_t seed) {
    if (!(volume_factor > 0.0)) throw UsageError("the tumour's volume factor must be positive");
    Rng rng(hash_combine(seed, 0x7C4u));
    Tumor t = planned;
    // Reshape: each lobe's radius and offset from the centroid change by a random fraction.
    for (auto& s : t.spheres) {
        s.radius_mm *= std::clamp(1.0 + reshape * rng.gaussian(), 1.0 - 3.0 * reshape, 1.0 + 3.0 * reshape);
        s.centre_mm = planned.centroid_mm + (s.centre_mm - planned.centroid_mm) *
                                                 std::clamp(1.0 + reshape * rng.gaussian(), 0.5, 1.5);
    }
    measure_tumor(t);
    // Then scale about the planned centroid to the asked volume (measured again: exact on the grid).
    const double k = std::cbrt(volume_factor * planned.volume_mm3 / t.volume_mm3);
    for (auto& s : t.spheres) {
        s.centre_mm = planned.centroid_mm + (s.centre_mm - planned.centroid_mm) * k;
        s.radius_mm *= k;
    }
    measure_tumor(t);
    return t;
}

Phantom build_phantom(const PhantomParams& p, const GridGeometry& grid) {
    if (grid.direction != glm::dmat3(1.0)) throw UsageError("phantom grids must have the identity direction");
    const std::uint64_t seed = p.seed;
    std::vector<Layer> L;
    const SolidPtr body = intersect(elliptic_cylinder_z(0, 12, 172, 122, kZMin, kZMax),
                                    box({-500, -500, kZMin}, {500, kCouchTopY, kZMax}));
    const SolidPtr muscle = intersect(elliptic_cylinder_z(0, 12, 160, 110, kZMin, kZMax),
                                      box({-500, -500, kZMin}, {500, kCouchTopY - 8, kZMax}));
    const SolidPtr wall = elliptic_cylinder_z(0, kWallCy, kWallA, kWallB, kZMin, kZMax);
    // Couch: carbon-fibre shells around a foam core.
    L.push_back({box({-260, kCouchTopY, kZMin}, {260, kCouchTopY + 3, kZMax}), constant_hu(300.0)});
    L.push_back({box({-260, kCouchTopY + 3, kZMin}, {260, kCouchTopY + 37, kZMax}), constant_hu(-950.0)});
    L.push_back({box({-260, kCouchTopY + 37, kZMin}, {260, kCouchTopY + 40, kZMax}), constant_hu(300.0)});
    L.push_back({body, constant_hu(-95.0)});  // skin and subcutaneous fat
    L.push_back({muscle, muscle_material(seed)});
    const SolidPtr lung_r = intersect(ellipsoid({-72, 5, 10}, {58, 88, 150}), wall);
    const SolidPtr lung_l = intersect(ellipsoid({74, 5, 10}, {56, 86, 148}), wall);
    L.push_back({lung_r, lung_material(seed)});
    L.push_back({lung_l, lung_material(seed)});
    L.push_back({intersect(elliptic_cylinder_z(0, -25, 40, 60, -90, 175), wall), constant_hu(-40.0)});  // mediastinum
    L.push_back({ellipsoid({15, -35, -25}, {66, 52, 59}), constant_hu(-90.0)});                       // epicardial fat
    L.push_back({ellipsoid({15, -35, -25}, {62, 48, 55}), constant_hu(40.0)});                        // heart
    {
        const Material blood = constant_hu(42.0);
        const std::vector<dvec3> aorta{{8, -28, -5}, {8, -25, 55}, {12, -5, 75}, {20, 20, 65}, {22, 25, 50}, {20, 28, kZMin}};
        for (std::size_t i = 0; i + 1 < aorta.size(); ++i)
            L.push_back({capsule(aorta[i], aorta[i + 1], i < 2 ? 14.0 : 12.0), blood});
    }
    // Trachea and main bronchi: soft-tissue wall, air lumen.
    const std::vector<std::pair<dvec3, dvec3>> airways{
        {{0, 5, 40}, {0, 5, kZMax}}, {{0, 5, 40}, {-38, 8, 12}}, {{0, 5, 40}, {40, 10, 8}}};
    for (const auto& [a, b] : airways) L.push_back({capsule(a, b, 10.5), constant_hu(40.0)});
    for (const auto& [a, b] : airways) L.push_back({capsule(a, b, 8.0), constant_hu(-1000.0)});
    Rng tree_rng(hash_combine(seed, 0x3u));
    // Hilar vessel trees towards the upper, middle/lingula and lower lung of each side.
    for (double side : {-1.0, 1.0}) {
        const SolidPtr& lung = side < 0 ? lung_r : lung_l;
        vessel_tree(L, lung, {31 * side, 5, 18}, {side, 0.0, 0.9}, tree_rng);
        vessel_tree(L, lung, {31 * side, 0, 10}, {side, -0.5, 0.1}, tree_rng);
        vessel_tree(L, lung, {31 * side, 10, 8}, {side, 0.4, -0.2}, tree_rng);
        vessel_tree(L, lung, {31 * side, 8, 0}, {0.8 * side, 0.3, -1.0}, tree_rng);
    }
    // Diaphragm domes: liver on the right, spleen/stomach (with its gas bubble) on the left.
    L.push_back({intersect(ellipsoid({-45, 10, -175}, {125, 105, 115}), muscle), constant_hu(55.0)});
    L.push_back({intersect(ellipsoid({50, 10, -190}, {110, 100, 115}), muscle), constant_hu(40.0)});
    L.push_back({ellipsoid({60, -20, -100}, {35, 28, 15}), constant_hu(-1000.0)});
    add_spine(L, seed);
    add_ribs(L, seed);
    // Sternum (cortex + marrow), scapulae (thin plates on the posterior chest), clavicles.
    L.push_back({elliptic_cylinder_z(0, -90, 15, 6, -70, 120), constant_hu(700.0)});
    L.push_back({elliptic_cylinder_z(0, -90, 12, 3.5, -68, 118), marrow_material(seed)});
    for (double side : {-1.0, 1.0}) {
        const dvec3 along = glm::normalize(dvec3(1.0, -0.55 * side, 0.0));
        const glm::dmat3 axes(along, dvec3(-along.y, along.x, 0.0), dvec3(0, 0, 1));
        L.push_back({intersect(ellipsoid({100 * side, 92, 70}, {50, 4.5, 70}, axes), body), constant_hu(650.0)});
        L.push_back({capsule({15 * side, -85, 150}, {120 * side, -40, 165}, 7.0), constant_hu(700.0)});
    }

    Phantom ph;
    ph.static_hu = VolumeF(grid, -1000.0f);
    for (const auto& layer : L) paint(ph.static_hu, *layer.solid, layer.material);

    // The tumour: must sit in lung at the reference position.
    const dvec3 centre = p.tumor_centre_mm ? *p.tumor_centre_mm : lobe_centre_mm(p.tumor_lobe);
    ph.tumor = make_tumor(centre, p.tumor_diameter_mm, p.tumor_hu, seed);
    const SolidPtr lungs = unite({lung_r, lung_l});
    for (const auto& s : ph.tumor.spheres)
        if (lungs->field(s.centre_mm) > -0.25 * s.radius_mm)
            throw UsageError("the tumour (centre " + std::to_string(centre.x) + ", " + std::to_string(centre.y) + ", " +
                             std::to_string(centre.z) + " mm) does not lie inside a lung");

    std::vector<SolidPtr> spheres;
    for (const auto& s : ph.tumor.spheres) spheres.push_back(sphere(s.centre_mm, s.radius_mm));
    const SolidPtr tumor_solid = unite(spheres);
    // What the tumour displaced in the lung (vessels, airway walls) moves with it: the lung it
    // uncovers is parenchyma, as around it. Left in the static anatomy, vessels inside the
    // tumour would be hidden in the planning CT yet appear behind the moving tumour: a
    // tumour-shaped residual no tracker can predict (+91 HU over the label at the default rll
    // tumour, which pulled the tracked position back towards the planning position).
    paint(ph.static_hu, *intersect(tumor_solid, lungs), lung_material(seed));
    ph.ct_hu = ph.static_hu;
    ph.label = VolumeU8(grid, 0);
    paint(ph.ct_hu, *tumor_solid, constant_hu(p.tumor_hu));

    // Label, and the lung the tumour displaces; then CT noise (shared by both volumes so the
    // static anatomy is exactly the CT outside the tumour) and integer HU.
    const Box3 tb = ph.tumor.bounds;
    const glm::dvec3 lo = grid.world_to_index(tb.lo), hi = grid.world_to_index(tb.hi);
    double lung_sum = 0.0, lung_w = 0.0;
    for (int k = std::max(0, int(std::floor(lo.z))); k <= std::min(grid.size[2] - 1, int(std::ceil(hi.z))); ++k)
        for (int j = std::max(0, int(std::floor(lo.y))); j <= std::min(grid.size[1] - 1, int(std::ceil(hi.y))); ++j)
            for (int i = std::max(0, int(std::floor(lo.x))); i <= std::min(grid.size[0] - 1, int(std::ceil(hi.x))); ++i) {
                const double cov = voxel_coverage(*tumor_solid, grid, i, j, k);
                if (cov >= 0.5) ph.label.at(i, j, k) = 1;
                lung_sum += cov * ph.static_hu.at(i, j, k);
                lung_w += cov;
            }
    if (lung_w > 0.0) ph.lung_hu_at_tumor = lung_sum / lung_w;

    if (p.keep_true_ct) ph.true_ct_hu = ph.ct_hu;  // before the noise: another scan gets its own
    const std::uint64_t noise_seed = hash_combine(seed, 0x9u);
    const double sigma = p.ct_noise_hu;
    parallel_for(grid.size[2], [&](int kb, int ke) {
        for (int k = kb; k < ke; ++k)
            for (int j = 0; j < grid.size[1]; ++j)
                for (int i = 0; i < grid.size[0]; ++i) {
                    const std::size_t idx = ph.static_hu.index(i, j, k);
                    float& s = ph.static_hu.voxels[idx];
                    float& c = ph.ct_hu.voxels[idx];
                    if (s <= -999.0f && c <= -999.0f) continue;  // no noise in air: keeps the volume compressible
                    const float n = float(hashed_unit_noise(hash_combine(noise_seed, idx)) * sigma);
                    s = std::round(s + n);
                    c = std::round(c + n);
                }
    });
    return ph;
}

}  // namespace lt::sim
