// Projection images: each format written here (OIIO or by hand) and read back with its
// integer values, row order and size checked; intensity conversion; previews.
#include "io/projection_io.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

#include "io/metaimage.h"
#include "support/test_support.h"

using namespace lt;

namespace {

template <class T>
void oiio_write(const std::string& path, int w, int h, int nch, OIIO::TypeDesc type, const std::vector<T>& px) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(w, h, nch, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);  // store the values given, not divided by alpha
    ASSERT_TRUE(out->open(path, spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(type, px.data())) << out->geterror();
    ASSERT_TRUE(out->close());
}

void write_file(const std::string& path, const std::string& s) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(s.data(), std::streamsize(s.size()));
}

template <class Fn>
void expect_input_error(Fn&& fn, const std::string& file_part, const std::string& problem_part) {
    try {
        fn();
        ADD_FAILURE() << "expected InputError containing '" << problem_part << "'";
    } catch (const InputError& e) {
        std::string what = e.what();
        EXPECT_NE(what.find(file_part), std::string::npos) << what;
        EXPECT_NE(what.find(problem_part), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
}

// 4x3 test pattern: value 40000 at the top-left, distinct elsewhere.
std::vector<std::uint16_t> pattern16() { return {40000, 1, 2, 3, 10, 11, 12, 13, 20, 21, 22, 65535}; }

void expect_pattern(const ImageF& img) {
    ASSERT_EQ(img.width, 4);
    ASSERT_EQ(img.height, 3);
    const auto p = pattern16();
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x) EXPECT_EQ(img.at(x, y), float(p[std::size_t(y * 4 + x)])) << x << "," << y;
}

CbctGeometry geometry_for(const std::string& dir, int cols, int rows, const std::string& file) {
    CbctGeometry g;
    g.detector.cols = cols;
    g.detector.rows = rows;
    g.base_dir = dir;
    ProjectionEntry e;
    e.file = file;
    g.projections.push_back(e);
    return g;
}

}  // namespace

TEST(ProjectionIo, Uint16TiffAndPngReadAsIntegerValues) {
    const std::string dir = test::scratch_dir("pio_int");
    oiio_write(dir + "/p.tif", 4, 3, 1, OIIO::TypeDesc::UINT16, pattern16());
    expect_pattern(read_image_file(dir + "/p.tif"));
    oiio_write(dir + "/p.png", 4, 3, 1, OIIO::TypeDesc::UINT16, pattern16());
    expect_pattern(read_image_file(dir + "/p.png"));
    // RGB 16-bit PNG holding grey (R = G = B): channel 0.
    std::vector<std::uint16_t> rgb;
    for (auto v : pattern16()) rgb.insert(rgb.end(), {v, v, v});
    oiio_write(dir + "/rgb.png", 4, 3, 3, OIIO::TypeDesc::UINT16, rgb);
    expect_pattern(read_image_file(dir + "/rgb.png"));
    // Grey + alpha: channel 0, alpha ignored.
    std::vector<std::uint16_t> ga;
    for (auto v : pattern16()) ga.insert(ga.end(), {v, std::uint16_t(7)});
    oiio_write(dir + "/ga.png", 4, 3, 2, OIIO::TypeDesc::UINT16, ga);
    expect_pattern(read_image_file(dir + "/ga.png"));
    // A real colour image is refused.
    rgb[3 * 5 + 1] = 999;
    oiio_write(dir + "/colour.png", 4, 3, 3, OIIO::TypeDesc::UINT16, rgb);
    expect_input_error([&] { read_image_file(dir + "/colour.png"); }, "colour.png", "colour image");
}

TEST(ProjectionIo, FloatTiffAndExrExact) {
    const std::string dir = test::scratch_dir("pio_float");
    ImageF img(5, 2);
    for (std::size_t i = 0; i < img.px.size(); ++i) img.px[i] = float(std::sin(double(i)) * 3.7 + 1e-7 * double(i));
    img.at(4, 1) = -1234.5678f;
    std::vector<float> v = img.px;
    oiio_write(dir + "/f.tiff", 5, 2, 1, OIIO::TypeDesc::FLOAT, v);
    ImageF t = read_image_file(dir + "/f.tiff");
    EXPECT_EQ(t.width, 5);
    EXPECT_EQ(t.height, 2);
    EXPECT_EQ(t.px, img.px);

    write_exr(dir + "/f.exr", img);
    ImageF e = read_image_file(dir + "/f.exr");
    EXPECT_EQ(e.width, 5);
    EXPECT_EQ(e.height, 2);
    EXPECT_EQ(e.px, img.px);
    auto in = OIIO::ImageInput::open(dir + "/f.exr");
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().nchannels, 1);
    EXPECT_EQ(in->spec().channelnames.at(0), "Y");
    EXPECT_EQ(in->spec().format, OIIO::TypeDesc::FLOAT);
    for (auto& f : std::filesystem::directory_iterator(dir))
        EXPECT_EQ(f.path().filename().string().find(".tmp-"), std::string::npos) << f.path();
}

TEST(ProjectionIo, ExrAndPngBytesDoNotDependOnTheClock) {
    // Golden-image and determinism checks compare files: no time stamp may leak in.
    const std::string dir = test::scratch_dir("pio_det");
    ImageF img(8, 8, 1.5f);
    img.at(3, 4) = -2.0f;
    write_exr(dir + "/a.exr", img);
    write_png_preview(dir + "/a.png", img, 0.0f, 4.0f);
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // capDate has 1 s resolution
    write_exr(dir + "/b.exr", img);
    write_png_preview(dir + "/b.png", img, 0.0f, 4.0f);
    auto bytes = [](const std::string& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_EQ(bytes(dir + "/a.exr"), bytes(dir + "/b.exr"));
    EXPECT_EQ(bytes(dir + "/a.png"), bytes(dir + "/b.png"));
}

TEST(ProjectionIo, HandBuiltPfmTopRowFirst) {
    const std::string dir = test::scratch_dir("pio_pfm");
    // As seen: top row 1 2 3, bottom row 4 5 6. PFM stores the bottom row first.
    const float bottom_first[6] = {4, 5, 6, 1, 2, 3};
    std::string le(reinterpret_cast<const char*>(bottom_first), sizeof bottom_first);
    write_file(dir + "/le.pfm", "Pf\n3 2\n-1.0\n" + le);
    ImageF a = read_image_file(dir + "/le.pfm");
    ASSERT_EQ(a.width, 3);
    ASSERT_EQ(a.height, 2);
    EXPECT_EQ(a.px, (std::vector<float>{1, 2, 3, 4, 5, 6}));
    // Big-endian variant (positive scale).
    std::string be = le;
    for (std::size_t i = 0; i < be.size(); i += 4) std::swap(be[i], be[i + 3]), std::swap(be[i + 1], be[i + 2]);
    write_file(dir + "/be.pfm", "Pf\n3 2\n1.0\n" + be);
    EXPECT_EQ(read_image_file(dir + "/be.pfm").px, (std::vector<float>{1, 2, 3, 4, 5, 6}));
}

TEST(ProjectionIo, MetaImage2dAndStackSlice) {
    const std::string dir = test::scratch_dir("pio_mha");
    GridGeometry g;
    g.size = {4, 3, 3};
    VolumeF stack(g);
    const auto p = pattern16();
    for (int k = 0; k < 3; ++k)
        for (std::size_t i = 0; i < 12; ++i) stack.voxels[std::size_t(k) * 12 + i] = float(p[i]) - float(k);
    write_metaimage(dir + "/stack.mha", stack, MetaElementType::Float, true);
    ImageF s = read_image_file(dir + "/stack.mha", 2);
    ASSERT_EQ(s.width, 4);
    ASSERT_EQ(s.height, 3);
    EXPECT_EQ(s.at(0, 0), 39998.0f);
    EXPECT_EQ(s.at(3, 2), 65533.0f);
    g.size[2] = 1;
    VolumeF one(g);
    for (std::size_t i = 0; i < 12; ++i) one.voxels[i] = float(p[i]);
    write_metaimage(dir + "/one.mhd", one, MetaElementType::UShort, false);
    expect_pattern(read_image_file(dir + "/one.mhd"));
    expect_input_error([&] { read_image_file(dir + "/stack.mha"); }, "stack.mha", "index_in_file");
    oiio_write(dir + "/p.tif", 4, 3, 1, OIIO::TypeDesc::UINT16, pattern16());
    expect_input_error([&] { read_image_file(dir + "/p.tif", 1); }, "p.tif", "index_in_file");
}

TEST(ProjectionIo, LoadProjectionChecksAndConvertsIntensities) {
    const std::string dir = test::scratch_dir("pio_load");
    std::filesystem::create_directories(dir + "/projections");
    // Line integrals: read as they are; path relative to base_dir.
    ImageF li(4, 3);
    for (std::size_t i = 0; i < li.px.size(); ++i) li.px[i] = 0.25f * float(i) - 0.5f;
    write_exr(dir + "/projections/p0.exr", li);
    CbctGeometry g = geometry_for(dir, 4, 3, "projections/p0.exr");
    EXPECT_EQ(load_projection(g, 0).px, li.px);
    // Wrong size.
    CbctGeometry wrong = geometry_for(dir, 5, 3, "projections/p0.exr");
    expect_input_error([&] { load_projection(wrong, 0); }, "p0.exr", "is 4x3, geometry says 5x3");
    // Missing, unsupported, garbage.
    expect_input_error([&] { load_projection(geometry_for(dir, 4, 3, "nope.exr"), 0); }, "nope.exr", "cannot open");
    write_file(dir + "/x.jpg", "not really");
    expect_input_error([&] { load_projection(geometry_for(dir, 4, 3, "x.jpg"), 0); }, "x.jpg", "unsupported");
    write_file(dir + "/bad.exr", std::string(200, 'z'));
    expect_input_error([&] { load_projection(geometry_for(dir, 4, 3, "bad.exr"), 0); }, "bad.exr", "cannot read");
    write_file(dir + "/bad.tif", std::string(200, 'z'));
    expect_input_error([&] { load_projection(geometry_for(dir, 4, 3, "bad.tif"), 0); }, "bad.tif", "cannot read");
    // NaN and Inf pixels.
    ImageF nan = li;
    nan.at(2, 1) = std::numeric_limits<float>::quiet_NaN();
    write_exr(dir + "/nan.exr", nan);
    expect_input_error([&] { load_projection(geometry_for(dir, 4, 3, "nan.exr"), 0); }, "nan.exr", "NaN pixel at (2, 1)");
    nan.at(2, 1) = std::numeric_limits<float>::infinity();
    write_exr(dir + "/inf.exr", nan);
    expect_input_error([&] { load_projection(geometry_for(dir, 4, 3, "inf.exr"), 0); }, "inf.exr", "Inf pixel");

    // Intensities (uint16 counts): -ln(I / I0) against a double reference.
    std::vector<std::uint16_t> counts = pattern16();
    counts[5] = 0;  // a dead pixel: clamped, counted
    oiio_write(dir + "/counts.tif", 4, 3, 1, OIIO::TypeDesc::UINT16, counts);
    CbctGeometry gi = geometry_for(dir, 4, 3, "counts.tif");
    gi.values = ProjectionValues::Intensity;
    gi.i0 = 50000.0;
    ProjectionLoadInfo info;
    ImageF L = load_projection(gi, 0, &info);
    EXPECT_EQ(info.clamped_pixels, 1u);
    EXPECT_NE(info.path.find("counts.tif"), std::string::npos);
    for (std::size_t i = 0; i < counts.size(); ++i) {
        const double I = i == 5 ? 50000.0 * 1e-6 : double(counts[i]);
        const double want = -std::log(I / 50000.0);
        if (!(std::abs(double(L.px[i]) - want) < 1e-6 * std::max(1.0, std::abs(want))))
            ADD_FAILURE() << "pixel " << i << ": " << L.px[i] << " vs " << want;
    }
    EXPECT_GT(L.at(0, 0), 0.0f);   // 40000 < I0: attenuated, positive line integral
    EXPECT_LT(L.at(3, 2), 0.0f);   // 65535 > I0: negative line integral, kept (noise)
    // Too many non-positive pixels: the series is probably not intensities.
    std::vector<std::uint16_t> dead(12, 0);
    dead[0] = 100;
    oiio_write(dir + "/dead.tif", 4, 3, 1, OIIO::TypeDesc::UINT16, dead);
    CbctGeometry gd = gi;
    gd.projections[0].file = "dead.tif";
    expect_input_error([&] { load_projection(gd, 0); }, "dead.tif", "11 of 12 pixels");
}

TEST(ProjectionIo, TruncatedFilesAreInputErrors) {
    const std::string dir = test::scratch_dir("pio_trunc");
    std::vector<std::uint16_t> px(64 * 64);
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = std::uint16_t((i * 7919) % 65536);
    ImageF f(64, 64);
    for (std::size_t i = 0; i < f.px.size(); ++i) f.px[i] = float(px[i]) * 0.5f;
    oiio_write(dir + "/t.tif", 64, 64, 1, OIIO::TypeDesc::UINT16, px);
    oiio_write(dir + "/t.png", 64, 64, 1, OIIO::TypeDesc::UINT16, px);
    write_exr(dir + "/t.exr", f);
    const float pfm_px[4] = {1, 2, 3, 4};
    write_file(dir + "/t.pfm", "Pf\n2 2\n-1.0\n" + std::string(reinterpret_cast<const char*>(pfm_px), 16));
    for (const char* name : {"t.tif", "t.png", "t.exr", "t.pfm"}) {
        const std::string path = dir + "/" + name;
        EXPECT_NO_THROW(read_image_file(path)) << name;
        const auto size = std::filesystem::file_size(path);
        std::filesystem::resize_file(path, size * 2 / 3);
        expect_input_error([&] { read_image_file(path); }, name, "");
    }
}

TEST(ProjectionIo, PngPreviewWindowLevel) {
    const std::string dir = test::scratch_dir("pio_png");
    ImageF img(5, 1);
    img.px = {0.0f, 100.0f, 200.0f, -50.0f, std::numeric_limits<float>::quiet_NaN()};
    write_png_preview(dir + "/prev.png", img, 100.0f, 200.0f);
    auto in = OIIO::ImageInput::open(dir + "/prev.png");
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().nchannels, 1);
    EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT8);
    std::vector<std::uint8_t> px(5);
    ASSERT_TRUE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT8, px.data()));
    // level - window/2 -> 0, level -> 127.5 (rounds to 128), level + window/2 -> 255.
    EXPECT_EQ(px, (std::vector<std::uint8_t>{0, 128, 255, 0, 0}));
}

TEST(ProjectionIo, AutoWindowLevel) {
    ImageF img(100, 1);
    for (int i = 0; i < 100; ++i) img.px[std::size_t(i)] = float(99 - i);
    img.px[7] = std::numeric_limits<float>::quiet_NaN();  // ignored; 99 finite values 0..99 minus 92
    float level = 0, window = 0;
    auto_window_level(img, level, window);
    // Finite values: 0..99 without 92 (99 values). 1st percentile index floor(0.01*98)=0 -> 0,
    // 99th: floor(0.99*98)=97 -> the 98th smallest = 98.
    EXPECT_FLOAT_EQ(level, 49.0f);
    EXPECT_FLOAT_EQ(window, 98.0f);
    ImageF flat(3, 3, 5.0f);
    auto_window_level(flat, level, window);
    EXPECT_FLOAT_EQ(level, 5.0f);
    EXPECT_FLOAT_EQ(window, 1.0f);
    ImageF none(2, 1, std::numeric_limits<float>::quiet_NaN());
    auto_window_level(none, level, window);
    EXPECT_FLOAT_EQ(level, 0.0f);
    EXPECT_FLOAT_EQ(window, 1.0f);
}
