// NaN/Inf pixels reach no tracker: every projection format the readers take refuses them with
// a one-line InputError naming the file (EXR is covered in tests/io/projection_io_test.cpp;
// these are the other formats, the stack slice, and the intensity conversion).
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "core/errors.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "support/test_support.h"

namespace lt {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN(), kInf = std::numeric_limits<float>::infinity();

CbctGeometry one_projection(const std::string& dir, const std::string& file, int index_in_file = -1) {
    CbctGeometry g;
    g.detector.cols = 4;
    g.detector.rows = 3;
    g.base_dir = dir;
    ProjectionEntry e;
    e.file = file;
    e.index_in_file = index_in_file;
    g.projections.push_back(e);
    return g;
}

// Runs load_projection and returns the InputError's message ("" when it loaded).
std::string load_error(const CbctGeometry& g) {
    try {
        load_projection(g, 0);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

void write_pfm(const std::string& path, const std::vector<float>& px, int w, int h) {
    std::ofstream f(path, std::ios::binary);
    f << "Pf\n" << w << " " << h << "\n-1.0\n";
    f.write(reinterpret_cast<const char*>(px.data()), std::streamsize(px.size() * 4));
}

TEST(ReaderNonFinite, PfmNaNAndBothInfinities) {
    const std::string dir = test::scratch_dir("numerics_nonfinite_pfm");
    std::vector<float> px(12, 0.5f);
    write_pfm(dir + "/ok.pfm", px, 4, 3);
    EXPECT_EQ(load_error(one_projection(dir, "ok.pfm")), "");
    for (float bad : {kNaN, kInf, -kInf}) {
        std::vector<float> b = px;
        b[6] = bad;
        write_pfm(dir + "/bad.pfm", b, 4, 3);
        const std::string msg = load_error(one_projection(dir, "bad.pfm"));
        EXPECT_NE(msg.find("bad.pfm"), std::string::npos) << msg;
        EXPECT_NE(msg.find(std::isnan(bad) ? "NaN" : "Inf"), std::string::npos) << msg;
        EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
    }
}

TEST(ReaderNonFinite, FloatTiffInfinity) {
    const std::string dir = test::scratch_dir("numerics_nonfinite_tif");
    std::vector<float> px(12, 1.0f);
    px[5] = -kInf;
    auto out = OIIO::ImageOutput::create(dir + "/p.tif");
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(dir + "/p.tif", OIIO::ImageSpec(4, 3, 1, OIIO::TypeDesc::FLOAT)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
    const std::string msg = load_error(one_projection(dir, "p.tif"));
    EXPECT_NE(msg.find("p.tif"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Inf"), std::string::npos) << msg;
}

TEST(ReaderNonFinite, StackSliceWithNaNOthersLoad) {
    const std::string dir = test::scratch_dir("numerics_nonfinite_stack");
    GridGeometry grid;
    grid.size = {4, 3, 3};
    VolumeF stack(grid, 2.0f);
    stack.at(1, 2, 1) = kNaN;
    write_metaimage(dir + "/s.mha", stack, MetaElementType::Float, false);
    EXPECT_EQ(load_error(one_projection(dir, "s.mha", 0)), "");
    EXPECT_EQ(load_error(one_projection(dir, "s.mha", 2)), "");
    const std::string msg = load_error(one_projection(dir, "s.mha", 1));
    EXPECT_NE(msg.find("s.mha"), std::string::npos) << msg;
    EXPECT_NE(msg.find("NaN"), std::string::npos) << msg;
}

TEST(ReaderNonFinite, IntensityInfinityIsRefusedNotConverted) {
    // -ln(Inf / I0) would be -Inf: the raw value is refused before the conversion.
    const std::string dir = test::scratch_dir("numerics_nonfinite_intensity");
    std::vector<float> px(12, 1000.0f);
    px[3] = kInf;
    write_pfm(dir + "/i.pfm", px, 4, 3);
    CbctGeometry g = one_projection(dir, "i.pfm");
    g.values = ProjectionValues::Intensity;
    g.i0 = 2000.0;
    const std::string msg = load_error(g);
    EXPECT_NE(msg.find("Inf"), std::string::npos) << msg;
    px[3] = 1000.0f;
    write_pfm(dir + "/i.pfm", px, 4, 3);
    ImageF li = load_projection(g, 0);
    if (!(std::abs(li.at(0, 0) - std::log(2.0)) < 1e-6)) ADD_FAILURE() << li.at(0, 0);
}

}  // namespace
}  // namespace lt
