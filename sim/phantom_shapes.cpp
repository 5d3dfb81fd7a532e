#include "sim/phantom_shapes.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace lt::sim {
namespace {

class Ellipsoid final : public Solid {
public:
    Ellipsoid(glm::dvec3 c, glm::dvec3 r, glm::dmat3 axes) : c_(c), r_(r), axes_t_(glm::transpose(axes)) {
        rmin_ = std::min({r.x, r.y, r.z});
        for (int i = 0; i < 3; ++i) {
            // Half extent along world axis i of the rotated ellipsoid.
            double s = 0.0;
            for (int j = 0; j < 3; ++j) s += (axes[j][i] * r[j]) * (axes[j][i] * r[j]);
            ext_[i] = std::sqrt(s);
        }
    }
    double field(const glm::dvec3& p) const override {
        const glm::dvec3 q = (axes_t_ * (p - c_)) / r_;
        // |q| has gradient norm <= 1/rmin, so (|q|-1)·rmin is 1-Lipschitz.
        return (glm::length(q) - 1.0) * rmin_;
    }
    Box3 bounds() const override { return {c_ - ext_, c_ + ext_}; }

private:
    glm::dvec3 c_, r_;
    glm::dmat3 axes_t_;
    glm::dvec3 ext_{0.0};
    double rmin_ = 0.0;
};

class EllipticCylinderZ final : public Solid {
public:
    EllipticCylinderZ(double cx, double cy, double a, double b, double z0, double z1)
        : cx_(cx), cy_(cy), a_(a), b_(b), z0_(z0), z1_(z1) {}
    double field(const glm::dvec3& p) const override {
        const double qx = (p.x - cx_) / a_, qy = (p.y - cy_) / b_;
        const double radial = (std::sqrt(qx * qx + qy * qy) - 1.0) * std::min(a_, b_);
        return std::max({radial, z0_ - p.z, p.z - z1_});
    }
    Box3 bounds() const override { return {{cx_ - a_, cy_ - b_, z0_}, {cx_ + a_, cy_ + b_, z1_}}; }

private:
    double cx_, cy_, a_, b_, z0_, z1_;
};

class Capsule final : public Solid {
public:
    Capsule(glm::dvec3 a, glm::dvec3 b, double r) : a_(a), b_(b), r_(r) {}
    double field(const glm::dvec3& p) const override {
        const glm::dvec3 ab = b_ - a_;
        const double len2 = glm::dot(ab, ab);
        const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a_, ab) / len2, 0.0, 1.0) : 0.0;
        return glm::length(p - (a_ + t * ab)) - r_;
    }
    Box3 bounds() const override { return {glm::min(a_, b_) - r_, glm::max(a_, b_) + r_}; }

private:
    glm::dvec3 a_, b_;
    double r_;
};

class BoxSolid final : public Solid {
public:
    BoxSolid(glm::dvec3 lo, glm::dvec3 hi) : lo_(lo), hi_(hi) {}
    double field(const glm::dvec3& p) const override {
        const glm::dvec3 d = glm::max(lo_ - p, p - hi_);
        return std::max({d.x, d.y, d.z});
    }
    Box3 bounds() const override { return {lo_, hi_}; }

private:
    glm::dvec3 lo_, hi_;
};

class Intersection final : public Solid {
public:
    Intersection(SolidPtr a, SolidPtr b) : a_(std::move(a)), b_(std::move(b)) {}
    double field(const glm::dvec3& p) const override { return std::max(a_->field(p), b_->field(p)); }
    Box3 bounds() const override {
        const Box3 x = a_->bounds(), y = b_->bounds();
        return {glm::max(x.lo, y.lo), glm::min(x.hi, y.hi)};
    }

private:
    SolidPtr a_, b_;
};

class Difference final : public Solid {
public:
    Difference(SolidPtr a, SolidPtr b) : a_(std::move(a)), b_(std::move(b)) {}
    double field(const glm::dvec3& p) const override { return std::max(a_->field(p), -b_->field(p)); }
    Box3 bounds() const override { return a_->bounds(); }

private:
    SolidPtr a_, b_;
};

class Union final : public Solid {
public:
    explicit Union(std::vector<SolidPtr> parts) : parts_(std::move(parts)) {}
    double field(const glm::dvec3& p) const override {
        double f = 1e30;
        for (const auto& s : parts_) f = std::min(f, s->field(p));
        return f;
    }
    Box3 bounds() const override {
        Box3 b{glm::dvec3(1e30), glm::dvec3(-1e30)};
        for (const auto& s : parts_) {
            const Box3 x = s->bounds();
            b.lo = glm::min(b.lo, x.lo);
            b.hi = glm::max(b.hi, x.hi);
        }
        return b;
    }

private:
    std::vector<SolidPtr> parts_;
};

}  // namespace

SolidPtr ellipsoid(glm::dvec3 c, glm::dvec3 r, glm::dmat3 axes) { return std::make_shared<Ellipsoid>(c, r, axes); }
SolidPtr elliptic_cylinder_z(double cx, double cy, double a, double b, double z0, double z1) {
    return std::make_shared<EllipticCylinderZ>(cx, cy, a, b, z0, z1);
}
SolidPtr capsule(glm::dvec3 a, glm::dvec3 b, double r) { return std::make_shared<Capsule>(a, b, r); }
SolidPtr box(glm::dvec3 lo, glm::dvec3 hi) { return std::make_shared<BoxSolid>(lo, hi); }
SolidPtr intersect(SolidPtr a, SolidPtr b) { return std::make_shared<Intersection>(std::move(a), std::move(b)); }
SolidPtr subtract(SolidPtr a, SolidPtr b) { return std::make_shared<Difference>(std::move(a), std::move(b)); }
SolidPtr unite(std::vector<SolidPtr> parts) { return std::make_shared<Union>(std::move(parts)); }

double voxel_coverage(const Solid& s, const GridGeometry& g, int i, int j, int k, int n) {
    const glm::dvec3 c = g.index_to_world(glm::dvec3(i, j, k));
    const double half_diag = 0.5 * glm::length(g.spacing_mm);
    const double f = s.field(c);
    if (f >= half_diag) return 0.0;
    if (f <= -half_diag) return 1.0;
    int in = 0;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
            for (int d = 0; d < n; ++d) {
                const glm::dvec3 off((a + 0.5) / n - 0.5, (b + 0.5) / n - 0.5, (d + 0.5) / n - 0.5);
                if (s.field(c + off * g.spacing_mm) < 0.0) ++in;
            }
    return double(in) / double(n * n * n);
}

void paint(VolumeF& hu, const Solid& s, const Material& m) {
    const GridGeometry& g = hu.grid;
    const Box3 b = s.bounds();
    if (b.empty()) return;
    const glm::dvec3 lo = g.world_to_index(b.lo), hi = g.world_to_index(b.hi);
    int i0 = std::max(0, int(std::floor(lo.x))), i1 = std::min(g.size[0] - 1, int(std::ceil(hi.x)));
    int j0 = std::max(0, int(std::floor(lo.y))), j1 = std::min(g.size[1] - 1, int(std::ceil(hi.y)));
    int k0 = std::max(0, int(std::floor(lo.z))), k1 = std::min(g.size[2] - 1, int(std::ceil(hi.z)));
    if (i1 < i0 || j1 < j0 || k1 < k0) return;
    parallel_for(k1 - k0 + 1, [&](int kb, int ke) {
        for (int k = k0 + kb; k < k0 + ke; ++k)
            for (int j = j0; j <= j1; ++j)
                for (int i = i0; i <= i1; ++i) {
                    const double cov = voxel_coverage(s, g, i, j, k);
                    if (cov <= 0.0) continue;
                    float& v = hu.at(i, j, k);
                    v = float(v + cov * (m(g.index_to_world(glm::dvec3(i, j, k))) - v));
                }
    }, 2);
}

}  // namespace lt::sim
