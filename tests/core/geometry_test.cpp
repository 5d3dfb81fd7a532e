// The geometry contract of DESIGN.md, checked with hand-computed positions.
#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry.h"

namespace lt {
namespace {

CbctGeometry default_geometry() {
    CbctGeometry g;
    g.sad_mm = 1000.0;
    g.sid_mm = 1536.0;
    g.detector = DetectorSpec{512, 384, 0.8, 0.6};
    g.isocenter_mm = glm::dvec3(10.0, -20.0, 30.0);
    return g;
}

void expect_near3(const glm::dvec3& a, const glm::dvec3& b, double tol) {
    for (int i = 0; i < 3; ++i)
        if (!(std::abs(a[i] - b[i]) < tol)) ADD_FAILURE() << "component " << i << ": " << a[i] << " vs " << b[i];
}

TEST(Geometry, SourceAtCardinalAngles) {
    const CbctGeometry g = default_geometry();
    const glm::dvec3 iso = g.isocenter_mm;
    // theta 0: anterior (-y); 90: patient's left (+x); 180: posterior; 270: right.
    expect_near3(ViewGeometry::make(g, 0.0).source_mm, iso + glm::dvec3(0, -1000, 0), 1e-9);
    expect_near3(ViewGeometry::make(g, 90.0).source_mm, iso + glm::dvec3(1000, 0, 0), 1e-9);
    expect_near3(ViewGeometry::make(g, 180.0).source_mm, iso + glm::dvec3(0, 1000, 0), 1e-9);
    expect_near3(ViewGeometry::make(g, 270.0).source_mm, iso + glm::dvec3(-1000, 0, 0), 1e-9);
    expect_near3(ViewGeometry::make(g, 0.0).detector_centre_mm, iso + glm::dvec3(0, 536, 0), 1e-9);
}

TEST(Geometry, IsocentreLandsOnDetectorCentre) {
    const CbctGeometry g = default_geometry();
    for (double a : {0.0, 33.0, 90.0, 181.5, 270.0, 359.0}) {
        glm::dvec2 cr;
        ASSERT_TRUE(ViewGeometry::make(g, a).project(g.isocenter_mm, cr));
        if (!(std::abs(cr.x - 255.5) < 1e-9 && std::abs(cr.y - 191.5) < 1e-9))
            ADD_FAILURE() << "angle " << a << ": " << cr.x << "," << cr.y;
    }
}

TEST(Geometry, SuperiorPointIsOnUpperRowsAndMagnified) {
    const CbctGeometry g = default_geometry();
    const ViewGeometry v = ViewGeometry::make(g, 0.0);
    glm::dvec2 cr;
    // 10 mm superior of the isocentre: row decreases by 10·(SID/SAD)/pv.
    ASSERT_TRUE(v.project(g.isocenter_mm + glm::dvec3(0, 0, 10), cr));
    EXPECT_NEAR(cr.y, 191.5 - 10.0 * 1.536 / 0.6, 1e-9);
    // At theta 0, û = +x: the patient's left is toward larger columns.
    ASSERT_TRUE(v.project(g.isocenter_mm + glm::dvec3(10, 0, 0), cr));
    EXPECT_NEAR(cr.x, 255.5 + 10.0 * 1.536 / 0.8, 1e-9);
}

TEST(Geometry, ProjectAndBackProjectRoundTrip) {
    CbctGeometry g = default_geometry();
    for (double a : {0.0, 45.0, 123.4, 300.0}) {
        const ViewGeometry v = ViewGeometry::make(g, a, glm::dvec2(3.5, -7.25));
        for (double c : {0.0, 100.25, 511.0})
            for (double r : {0.0, 77.5, 383.0}) {
                const Ray ray = v.ray_through(c, r);
                // Any point along the ray projects back to the same pixel.
                for (double t : {200.0, 1000.0, 1400.0}) {
                    glm::dvec2 cr;
                    ASSERT_TRUE(v.project(ray.origin_mm + t * ray.dir, cr));
                    if (!(std::abs(cr.x - c) < 1e-7 && std::abs(cr.y - r) < 1e-7))
                        ADD_FAILURE() << a << " " << c << " " << r << " -> " << cr.x << " " << cr.y;
                }
            }
    }
}

TEST(Geometry, PointBehindSourceDoesNotProject) {
    const CbctGeometry g = default_geometry();
    const ViewGeometry v = ViewGeometry::make(g, 0.0);
    glm::dvec2 cr(-1, -1);
    EXPECT_FALSE(v.project(g.isocenter_mm + glm::dvec3(0, -2000, 0), cr));
}

}  // namespace
}  // namespace lt
