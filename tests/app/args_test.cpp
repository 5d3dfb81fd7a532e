// The strict option parser: unknown options, missing values and bad numbers are errors.
#include <gtest/gtest.h>

#include "app/args.h"
#include "core/errors.h"

namespace lt {
namespace {

TEST(Args, ParsesOptionsFlagsAndInlineValues) {
    Args a({"--out", "dir", "--report", "--k=2.5"}, {"out", "k"}, {"report"});
    EXPECT_EQ(a.str("out"), "dir");
    EXPECT_TRUE(a.flag("report"));
    EXPECT_DOUBLE_EQ(a.number_or("k", 0.0, 0.0, 10.0), 2.5);
    EXPECT_EQ(a.int_or("missing", 7, 0, 10), 7);
}

TEST(Args, RejectsUnknownAndMalformed) {
    EXPECT_THROW(Args({"--nope", "1"}, {"out"}), UsageError);
    EXPECT_THROW(Args({"--out"}, {"out"}), UsageError);
    EXPECT_THROW(Args({"stray"}, {"out"}), UsageError);
    EXPECT_THROW(Args({"--report=1"}, {}, {"report"}), UsageError);
    Args a({"--k", "nan", "--n", "2.5", "--r", "1,2,3"}, {"k", "n", "r"});
    EXPECT_THROW(a.number_or("k", 0, 0, 1), UsageError);
    EXPECT_THROW(a.int_or("n", 0, 0, 10), UsageError);
    EXPECT_THROW(a.rect_or_empty("r"), UsageError);
    EXPECT_THROW(a.str("absent"), UsageError);
}

TEST(Args, OnOffIsOnOrOffOnly) {
    Args a({"--x", "on", "--y", "off", "--z", "yes"}, {"x", "y", "z"});
    EXPECT_TRUE(a.on_off_or("x", false));
    EXPECT_FALSE(a.on_off_or("y", true));
    EXPECT_TRUE(a.on_off_or("absent", true));
    EXPECT_FALSE(a.on_off_or("absent", false));
    EXPECT_THROW(a.on_off_or("z", true), UsageError);
}

TEST(Args, RangeChecked) {
    Args a({"--k", "11"}, {"k"});
    EXPECT_THROW(a.number_or("k", 0, 0, 10), UsageError);
}

TEST(Args, RectParses) {
    Args a({"--roi", "1,2,30,40"}, {"roi"});
    EXPECT_EQ(a.rect_or_empty("roi"), (RectI{1, 2, 30, 40}));
    Args b({"--roi", "1,2,0,40"}, {"roi"});
    EXPECT_THROW(b.rect_or_empty("roi"), UsageError);
}

}  // namespace
}  // namespace lt

// --isocenter-mm places a scan folder's isocentre in the CT (app/geometry_args.h).
#include "app/geometry_args.h"
#include "io/geometry_json.h"
#include "support/test_support.h"

TEST(GeometryArgs, IsocenterOptionReplacesTheGeometrysAndIsChecked) {
    const std::string dir = lt::test::scratch_dir("geometry_args");
    lt::CbctGeometry g = lt::test::stack_geometry(8, 8, 2, "stack.mha");
    g.isocenter_mm = glm::dvec3(5.0, 6.0, 7.0);
    lt::write_geometry_json(dir + "/g.json", g);
    const lt::Args plain({"--geometry", dir + "/g.json"}, {"geometry", "isocenter-mm"});
    EXPECT_EQ(lt::read_geometry_arg(plain, dir + "/g.json").isocenter_mm, glm::dvec3(5.0, 6.0, 7.0));
    const lt::Args moved({"--isocenter-mm", "1.5,-2,30"}, {"geometry", "isocenter-mm"});
    const lt::CbctGeometry m = lt::read_geometry_arg(moved, dir + "/g.json");
    EXPECT_EQ(m.isocenter_mm, glm::dvec3(1.5, -2.0, 30.0));
    EXPECT_EQ(m.projections.size(), g.projections.size());
    for (const char* bad : {"1,2", "1,2,nan", "1,2,1e9", "a,b,c"}) {
        const lt::Args b({"--isocenter-mm", bad}, {"isocenter-mm"});
        EXPECT_THROW(lt::parse_isocenter(b), lt::UsageError) << bad;
    }
}
