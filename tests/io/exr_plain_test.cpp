// The plain-EXR reader (io/exr_plain.h) against OpenImageIO on the same files: the plain files
// it takes give the same pixels, everything else and every displaced chunk is left to OpenEXR.
#include "io/exr_plain.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/memory_budget.h"
#include "io/byte_reader.h"
#include "io/exr_header.h"
#include "io/projection_io.h"
#include "support/test_support.h"

namespace lt {
namespace {

ImageF pattern(int w, int h) {
    ImageF img(w, h);
    for (std::size_t i = 0; i < img.px.size(); ++i) img.px[i] = float(std::sin(0.37 * double(i)) * 5.0 + 1e-6 * double(i));
    img.at(w - 1, h - 1) = std::nanf("");  // a NaN goes through as it is (load_projection reports it)
    return img;
}

std::vector<float> oiio_pixels(const std::string& path, int nch = 1) {
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    std::vector<float> px(std::size_t(in->spec().width) * in->spec().height * nch);
    EXPECT_TRUE(in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, px.data()));
    return px;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

TEST(ExrPlain, OurFilesArePlainAndReadAsOpenImageIoReadsThem) {
    const std::string dir = test::scratch_dir("exr_plain");
    for (auto [w, h] : {std::pair{1, 1}, std::pair{7, 3}, std::pair{64, 48}, std::pair{513, 2}}) {
        const ImageF img = pattern(w, h);
        const std::string path = dir + "/p.exr";
        write_exr(path, img);
        std::vector<std::uint8_t> head;
        const ExrLayout layout = check_exr_header(path, memory_budget_bytes(), &head);
        ASSERT_TRUE(layout.plain) << w << "x" << h;
        EXPECT_EQ(layout.width, w);
        EXPECT_EQ(layout.height, h);
        const std::optional<ImageF> got = read_plain_exr(path, layout, head);
        ASSERT_TRUE(got.has_value());
        EXPECT_TRUE(same_bits(got->px, img.px)) << w << "x" << h;
        EXPECT_TRUE(same_bits(got->px, oiio_pixels(path))) << w << "x" << h;
        EXPECT_TRUE(same_bits(read_image_file(path).px, img.px));
    }
}

TEST(ExrPlain, OtherLayoutsAreLeftToOpenExr) {
    const std::string dir = test::scratch_dir("exr_not_plain");
    const ImageF img = pattern(16, 9);
    struct Case {
        const char* name;
        OIIO::TypeDesc type;
        const char* compression;
        int nch;
        int x0;
    };
    for (const Case& c : {Case{"zip", OIIO::TypeDesc::FLOAT, "zip", 1, 0}, Case{"half", OIIO::TypeDesc::HALF, "none", 1, 0},
                          Case{"two", OIIO::TypeDesc::FLOAT, "none", 2, 0}, Case{"offset", OIIO::TypeDesc::FLOAT, "none", 1, 3}}) {
        const std::string path = dir + "/" + c.name + ".exr";
        std::vector<float> px;
        for (float v : img.px)
            for (int k = 0; k < c.nch; ++k) px.push_back(std::isnan(v) ? 0.0f : v);
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out);
        OIIO::ImageSpec spec(16, 9, c.nch, c.type);
        spec.x = c.x0;  // a data window not at the origin
        spec.full_x = 0;
        spec.attribute("compression", c.compression);
        ASSERT_TRUE(out->open(path, spec)) << out->geterror();
        ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        ASSERT_TRUE(out->close());
        std::vector<std::uint8_t> head;
        const ExrLayout layout = check_exr_header(path, memory_budget_bytes(), &head);
        EXPECT_FALSE(layout.plain) << c.name;
        EXPECT_FALSE(read_plain_exr(path, layout, head).has_value()) << c.name;
        if (c.nch == 1) {  // and read_image_file still reads it, through OpenImageIO
            const ImageF back = read_image_file(path);
            EXPECT_EQ(back.width, 16) << c.name;
            EXPECT_EQ(back.height, 9) << c.name;
            EXPECT_TRUE(same_bits(back.px, oiio_pixels(path))) << c.name;
        }
    }
}

// A plain header with a displaced chunk: the fast path declines (nullopt), whatever OpenEXR
// then makes of the file.
TEST(ExrPlain, AChunkOutOfPlaceIsLeftToOpenExr) {
    const std::string dir = test::scratch_dir("exr_plain_bad");
    const ImageF img = pattern(8, 4);
    const std::string good = dir + "/good.exr";
    write_exr(good, img);
    const ExrLayout layout = check_exr_header(good, memory_budget_bytes());
    ASSERT_TRUE(layout.plain);
    const std::vector<std::uint8_t> bytes = read_file_bytes(good);
    const std::size_t table = layout.header_bytes, first_chunk = table + 8 * 4, chunk = 8 + 4 * 8;
    ASSERT_EQ(bytes.size(), first_chunk + 4 * chunk);
    auto expect_declined = [&](const char* what, std::vector<std::uint8_t> b) {
        const std::string path = dir + "/bad.exr";
        write_bytes(path, b);
        std::vector<std::uint8_t> head;  // walked as read_image_file walks it
        const ExrLayout walked = check_exr_header(path, memory_budget_bytes(), &head);
        EXPECT_FALSE(read_plain_exr(path, walked, head).has_value()) << what;
        try {
            (void)read_image_file(path);  // OpenEXR's to read or to refuse; never a crash
        } catch (const InputError&) {
        }
    };
    std::vector<std::uint8_t> b = bytes;
    b[table + 8 * 2] ^= 1;  // row 2's line offset
    expect_declined("line offset", b);
    b = bytes;
    b[first_chunk + chunk * 1] = 3;  // row 1's chunk says it is row 3
    expect_declined("chunk row", b);
    b = bytes;
    b[first_chunk + chunk * 3 + 4] = 0;  // row 3's chunk declares 0 bytes
    expect_declined("chunk size", b);
    b = bytes;
    b.push_back(0);  // a byte past the last chunk
    expect_declined("trailing byte", b);
    b = bytes;
    b.pop_back();  // truncated
    expect_declined("truncated", b);
}

}  // namespace
}  // namespace lt
