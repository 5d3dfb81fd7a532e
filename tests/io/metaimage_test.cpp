// MetaImage: round trips for every element type, hand-written headers (ITK conventions),
// and every kind of broken file.
#include "io/metaimage.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace lt;

namespace {

void write_file(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

template <class T>
std::string le_bytes(const std::vector<T>& v) {
    std::string s(v.size() * sizeof(T), '\0');
    std::memcpy(s.data(), v.data(), s.size());
    return s;
}

std::string zlib_compress(const std::string& raw) {
    uLongf n = compressBound(uLong(raw.size()));
    std::string out(n, '\0');
    compress2(reinterpret_cast<Bytef*>(out.data()), &n, reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()), 6);
    out.resize(n);
    return out;
}

// A rotation about an oblique axis, so every entry of the matrix matters.
glm::dmat3 oblique_rotation() {
    const double a = 0.3, b = -0.7, c = 1.1;
    glm::dmat3 rx(1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a));
    glm::dmat3 ry(std::cos(b), 0, -std::sin(b), 0, 1, 0, std::sin(b), 0, std::cos(b));
    glm::dmat3 rz(std::cos(c), std::sin(c), 0, -std::sin(c), std::cos(c), 0, 0, 0, 1);
    return rz * ry * rx;
}

GridGeometry test_grid() {
    GridGeometry g;
    g.size = {5, 4, 3};
    g.origin_mm = {-12.5, 33.25, 101.0};
    g.spacing_mm = {0.75, 1.25, 2.5};
    g.direction = oblique_rotation();
    return g;
}

struct TypeCase {
    MetaElementType type;
    double lo, hi;
    bool integer;
};

const TypeCase kTypes[] = {
    {MetaElementType::UChar, 0, 255, true},          {MetaElementType::Char, -128, 127, true},
    {MetaElementType::UShort, 0, 65535, true},       {MetaElementType::Short, -32768, 32767, true},
    {MetaElementType::UInt, 0, 4294967295.0, true},  {MetaElementType::Int, -2147483648.0, 2147483647.0, true},
    {MetaElementType::Float, -1e30, 1e30, false},    {MetaElementType::Double, -1e30, 1e30, false},
};

// What storing v as the type must give back: nearest integer, clamped, computed in double.
double expected_stored(const TypeCase& tc, float v) {
    if (!tc.integer) return double(v);
    double r = std::nearbyint(double(v));
    if (r < tc.lo) r = tc.lo;
    if (r > tc.hi) r = tc.hi;
    return double(float(r));
}

void expect_same_grid(const GridGeometry& a, const GridGeometry& b) {
    for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(a.size[d], b.size[d]);
        if (!(std::abs(a.origin_mm[d] - b.origin_mm[d]) < 1e-12)) ADD_FAILURE() << "origin " << d;
        if (!(std::abs(a.spacing_mm[d] - b.spacing_mm[d]) < 1e-12)) ADD_FAILURE() << "spacing " << d;
        for (int e = 0; e < 3; ++e)
            if (!(std::abs(a.direction[d][e] - b.direction[d][e]) < 1e-12)) ADD_FAILURE() << "direction " << d << e;
    }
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
        EXPECT_EQ(what.find('\n'), std::string::npos) << "message must be one line: " << what;
    }
}

std::string header(const std::string& dims, const std::string& type, const std::string& extra = "",
                   const std::string& data_file = "LOCAL") {
    return "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n" + extra +
           "DimSize = " + dims + "\nElementType = " + type + "\nElementDataFile = " + data_file + "\n";
}

}  // namespace

TEST(MetaImage, RoundTripEveryTypeCompressedAndNotMhaAndMhd) {
    const std::string dir = test::scratch_dir("mi_roundtrip");
    const GridGeometry g = test_grid();
    for (const TypeCase& tc : kTypes) {
        VolumeF v(g);
        for (std::size_t i = 0; i < v.voxels.size(); ++i) {
            // Spans the type's range, includes out-of-range, negative and fractional values.
            double t = double(i) / double(v.voxels.size() - 1);
            double x = (tc.integer ? (tc.lo - 10.0) + t * (tc.hi - tc.lo + 20.0) : -1234.5 + 2469.0 * t) + 0.37;
            v.voxels[i] = float(x);
        }
        v.voxels[1] = 2.5f;   // ties go to even
        v.voxels[2] = -2.6f;  // rounds to -3 (or clamps to 0 for unsigned)
        for (bool compress : {false, true}) {
            for (const char* ext : {".mha", ".mhd"}) {
                const std::string name = std::string("t") + std::to_string(int(tc.type)) + (compress ? "z" : "r") + ext;
                const std::string path = dir + "/" + name;
                write_metaimage(path, v, tc.type, compress);
                MetaImage m = read_metaimage(path);
                EXPECT_EQ(m.ndims, 3);
                EXPECT_EQ(m.element_type, tc.type) << name;
                expect_same_grid(m.grid, g);
                ASSERT_EQ(m.data.size(), v.voxels.size());
                std::size_t bad = 0;
                for (std::size_t i = 0; i < m.data.size(); ++i)
                    if (!(double(m.data[i]) == expected_stored(tc, v.voxels[i]))) ++bad;
                EXPECT_EQ(bad, 0u) << name;
                if (tc.integer) {
                    EXPECT_EQ(m.data[1], 2.0f) << name;
                }
            }
        }
    }
    // No temporary files left behind.
    for (auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(MetaImage, LabelRoundTripAndGridCheck) {
    const std::string dir = test::scratch_dir("mi_label");
    GridGeometry g = test_grid();
    VolumeU8 lab(g);
    for (std::size_t i = 0; i < lab.voxels.size(); ++i) lab.voxels[i] = std::uint8_t((i * 37) % 256);
    for (bool compress : {false, true}) {
        const std::string path = dir + (compress ? "/lab_z.mhd" : "/lab.mha");
        write_metaimage(path, lab, compress);
        VolumeU8 back = read_label(path, g);
        EXPECT_EQ(back.voxels, lab.voxels);
        GridGeometry other = g;
        other.origin_mm.x += 0.5;
        expect_input_error([&] { read_label(path, other); }, path, "differs from CT");
        other = g;
        other.size[2] = 4;
        expect_input_error([&] { read_label(path, other); }, path, "differs from CT");
    }
    // Labels stored as float must hold non-negative integers <= 255.
    VolumeF f(g, 0.0f);
    f.voxels[7] = 0.5f;
    write_metaimage(dir + "/frac.mha", f, MetaElementType::Float, false);
    expect_input_error([&] { read_label(dir + "/frac.mha", g); }, "frac.mha", "not an integer");
    f.voxels[7] = 300.0f;
    write_metaimage(dir + "/big.mha", f, MetaElementType::Float, false);
    expect_input_error([&] { read_label(dir + "/big.mha", g); }, "big.mha", "0..255");
    f.voxels[7] = -1.0f;
    write_metaimage(dir + "/neg.mha", f, MetaElementType::Short, false);
    expect_input_error([&] { read_label(dir + "/neg.mha", g); }, "neg.mha", "0..255");
    f.voxels[7] = 1.0f;
    write_metaimage(dir + "/ok.mha", f, MetaElementType::Short, true);
    VolumeU8 ok = read_label(dir + "/ok.mha", g);
    EXPECT_EQ(ok.voxels[7], 1);
    EXPECT_EQ(ok.voxels[8], 0);
}

TEST(MetaImage, HandWrittenItkStyleHeaderBigEndianAndSynonyms) {
    const std::string dir = test::scratch_dir("mi_hand");
    // TransformMatrix in ITK's order: the first three numbers are the direction of axis i.
    const std::string hdr =
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nElementByteOrderMSB = True\n"
        "Comment = written by hand\nCenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\n"
        "ITK_InputFilterName = MetaImageIO\nITK_original_direction = 1 0 0 0 1 0 0 0 1\n0008|0060 = CT\n"
        "Rotation = 0 1 0 -1 0 0 0 0 1\nOrigin = 10 20 30\nElementSpacing = 2 3 4\nElementSize = 2 3 4\n"
        "DimSize = 3 2 2\nElementNumberOfChannels = 1\nElementType = MET_SHORT\nElementDataFile = LOCAL\n";
    std::string data;
    for (int v : {1, -2, 300, -32768, 32767, 0, 7, 8, 9, 10, 11, -12}) {
        std::uint16_t u = std::uint16_t(std::int16_t(v));
        data += char(u >> 8);
        data += char(u & 0xff);
    }
    write_file(dir + "/be.mha", hdr + data);
    MetaImage m = read_metaimage(dir + "/be.mha");
    const std::vector<float> want = {1, -2, 300, -32768, 32767, 0, 7, 8, 9, 10, 11, -12};
    EXPECT_EQ(m.data, want);
    EXPECT_EQ(m.element_type, MetaElementType::Short);
    // Voxel (1,0,0) lies one spacing (2 mm) along the i axis (0, 1, 0): (10, 22, 30).
    glm::dvec3 p = m.grid.index_to_world({1, 0, 0});
    EXPECT_DOUBLE_EQ(p.x, 10.0);
    EXPECT_DOUBLE_EQ(p.y, 22.0);
    EXPECT_DOUBLE_EQ(p.z, 30.0);
    // Voxel (0,1,0): 3 mm along the j axis (-1, 0, 0): (7, 20, 30).
    p = m.grid.index_to_world({0, 1, 0});
    EXPECT_DOUBLE_EQ(p.x, 7.0);
    EXPECT_DOUBLE_EQ(p.y, 20.0);
    p = m.grid.index_to_world({0, 0, 1});
    EXPECT_DOUBLE_EQ(p.z, 34.0);

    // Position / Orientation synonyms, CRLF line ends, float data.
    const std::string hdr2 =
        "NDims = 3\r\nDimSize = 2 1 1\r\nPosition = 1 2 3\r\nOrientation = 1 0 0 0 1 0 0 0 1\r\n"
        "ElementType = MET_FLOAT\r\nElementDataFile = LOCAL\r\n";
    write_file(dir + "/pos.mha", hdr2 + le_bytes(std::vector<float>{0.25f, -7.5f}));
    MetaImage m2 = read_metaimage(dir + "/pos.mha");
    EXPECT_EQ(m2.data, (std::vector<float>{0.25f, -7.5f}));
    EXPECT_DOUBLE_EQ(m2.grid.origin_mm.z, 3.0);
}

TEST(MetaImage, MhdWithRawHeaderSizeAndCompressedWithoutSize) {
    const std::string dir = test::scratch_dir("mi_mhd");
    const std::vector<std::uint16_t> vals = {0, 1, 40000, 65535, 12, 13};
    // HeaderSize skips a foreign preamble in the raw file.
    write_file(dir + "/a.raw", std::string(17, 'x') + le_bytes(vals));
    write_file(dir + "/a.mhd", header("3 2 1", "MET_USHORT", "HeaderSize = 17\n", "a.raw"));
    MetaImage m = read_metaimage(dir + "/a.mhd");
    EXPECT_EQ(m.data, (std::vector<float>{0, 1, 40000, 65535, 12, 13}));
    // HeaderSize = -1: the data are the last bytes of the file.
    write_file(dir + "/b.raw", std::string(5, 'y') + le_bytes(vals));
    write_file(dir + "/b.mhd", header("3 2 1", "MET_USHORT", "HeaderSize = -1\n", "b.raw"));
    EXPECT_EQ(read_metaimage(dir + "/b.mhd").data, m.data);
    // Compressed, no CompressedDataSize (it is optional), data file in a subfolder.
    fs::create_directories(dir + "/sub");
    write_file(dir + "/sub/c.zraw", zlib_compress(le_bytes(vals)));
    write_file(dir + "/c.mhd", header("3 2 1", "MET_USHORT", "CompressedData = True\n", "sub/c.zraw"));
    EXPECT_EQ(read_metaimage(dir + "/c.mhd").data, m.data);
    // NDims = 2 with 2x2 TransformMatrix.
    write_file(dir + "/d.mha",
               "NDims = 2\nDimSize = 3 2\nElementSpacing = 0.5 0.25\nOffset = 1 2\nTransformMatrix = 0 1 1 0\n"
               "ElementType = MET_USHORT\nElementDataFile = LOCAL\n" + le_bytes(vals));
    MetaImage d = read_metaimage(dir + "/d.mha");
    EXPECT_EQ(d.ndims, 2);
    EXPECT_EQ(d.grid.size[2], 1);
    EXPECT_EQ(d.data, m.data);
    glm::dvec3 p = d.grid.index_to_world({1, 0, 0});
    EXPECT_DOUBLE_EQ(p.x, 1.0);
    EXPECT_DOUBLE_EQ(p.y, 2.5);
    expect_input_error([&] { read_ct_hu(dir + "/d.mha"); }, "d.mha", "3D");
}

TEST(MetaImage, SliceOfStackRawAndCompressed) {
    const std::string dir = test::scratch_dir("mi_slice");
    GridGeometry g;
    g.size = {7, 5, 6};
    g.origin_mm = {1, 2, 3};
    g.spacing_mm = {1, 1, 0.5};
    VolumeF v(g);
    for (int k = 0; k < 6; ++k)
        for (int j = 0; j < 5; ++j)
            for (int i = 0; i < 7; ++i) v.at(i, j, k) = float(1000 * k + 10 * j + i);
    for (bool compress : {false, true}) {
        for (const char* ext : {".mha", ".mhd"}) {
            const std::string path = dir + "/stack" + (compress ? "z" : "r") + ext;
            write_metaimage(path, v, MetaElementType::UShort, compress);
            for (int k : {0, 3, 5}) {
                MetaImage s = read_metaimage_slice(path, k);
                EXPECT_EQ(s.ndims, 2);
                EXPECT_EQ(s.grid.size[0], 7);
                EXPECT_EQ(s.grid.size[1], 5);
                EXPECT_EQ(s.grid.size[2], 1);
                ASSERT_EQ(s.data.size(), 35u);
                for (int j = 0; j < 5; ++j)
                    for (int i = 0; i < 7; ++i) EXPECT_EQ(s.data[std::size_t(j * 7 + i)], float(1000 * k + 10 * j + i));
                EXPECT_DOUBLE_EQ(s.grid.origin_mm.z, 3.0 + 0.5 * k);
            }
            expect_input_error([&] { read_metaimage_slice(path, 6); }, path, "out of range");
            expect_input_error([&] { read_metaimage_slice(path, 0x7fffffff); }, path, "out of range");
            expect_input_error([&] { read_metaimage_slice(path, -1); }, path, "index_in_file is needed");
        }
    }
    // A 3D file holding one slice reads as a 2D image without an index.
    GridGeometry one = g;
    one.size[2] = 1;
    write_metaimage(dir + "/one.mha", VolumeF(one, 3.0f), MetaElementType::Float, true);
    MetaImage o = read_metaimage_slice(dir + "/one.mha", -1);
    EXPECT_EQ(o.ndims, 2);
    EXPECT_EQ(o.data, std::vector<float>(35, 3.0f));
    // A slice needs only its own memory: a cap below the stack but above one slice is fine.
    MetaReadOptions small;
    small.memory_cap_bytes = 35 * 4;
    EXPECT_EQ(read_metaimage_slice(dir + "/stackr.mha", 2, small).data.size(), 35u);
    expect_input_error([&] { read_metaimage(dir + "/stackr.mha", small); }, "stackr.mha", "memory cap");
}

TEST(MetaImage, CompressedStreamLargerThanReadBuffers) {
    // Random doubles hardly compress, so the zlib stream spans several input refills and
    // inflate hands back pieces that split elements: every element must still be exact.
    const std::string dir = test::scratch_dir("mi_bigz");
    GridGeometry g;
    g.size = {64, 48, 40};
    VolumeF v(g);
    std::uint64_t x = 88172645463325252ull;
    for (float& f : v.voxels) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        f = float(double(x % 2000001) * 1e-3 - 1000.0);
    }
    write_metaimage(dir + "/big.mha", v, MetaElementType::Double, true);
    EXPECT_GT(std::filesystem::file_size(dir + "/big.mha"), std::uintmax_t(2) << 18);  // > 2 read buffers
    EXPECT_EQ(read_metaimage(dir + "/big.mha").data, v.voxels);
    MetaImage s = read_metaimage_slice(dir + "/big.mha", 13);
    const std::size_t slice = 64 * 48;
    EXPECT_TRUE(std::equal(s.data.begin(), s.data.end(), v.voxels.begin() + std::ptrdiff_t(13 * slice)));
    // Same data big-endian, hand-compressed: byte swapping on the compressed path.
    std::string be;
    for (float f : v.voxels) {
        double d = f;
        unsigned char b[8];
        std::memcpy(b, &d, 8);
        for (int i = 7; i >= 0; --i) be += char(b[i]);
    }
    std::string hdr = header("64 48 40", "MET_DOUBLE", "CompressedData = True\n");
    hdr.replace(hdr.find("MSB = False"), 11, "MSB = True");
    write_file(dir + "/be.mha", hdr + zlib_compress(be));
    EXPECT_EQ(read_metaimage(dir + "/be.mha").data, v.voxels);
}

TEST(MetaImage, BadFiles) {
    const std::string dir = test::scratch_dir("mi_bad");
    const std::string four_floats = le_bytes(std::vector<float>{1, 2, 3, 4});
    auto bad = [&](const std::string& name, const std::string& contents, const std::string& problem) {
        const std::string path = dir + "/" + name;
        write_file(path, contents);
        expect_input_error([&] { read_metaimage(path); }, name, problem);
    };
    expect_input_error([&] { read_metaimage(dir + "/missing.mha"); }, "missing.mha", "cannot open");
    bad("empty.mha", "", "no ElementDataFile");
    bad("nodata.mha", "NDims = 3\nDimSize = 2 2 1\nElementType = MET_FLOAT\nElementDataFile = LOCAL", "truncated: 0 bytes");
    bad("headeronly.mha", header("2 2 1", "MET_FLOAT"), "truncated: 0 bytes");
    bad("garbage.mha", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(100, '\0'), "");
    bad("trunc.mha", header("2 2 1", "MET_FLOAT") + four_floats.substr(0, 10), "truncated");
    bad("extra.mha", header("2 2 1", "MET_FLOAT") + four_floats + "xx", "mismatch");
    bad("dimcount.mha", header("2 2", "MET_FLOAT") + four_floats, "DimSize");
    bad("zero.mha", header("2 0 1", "MET_FLOAT") + four_floats, "positive");
    bad("negative.mha", header("2 -2 1", "MET_FLOAT") + four_floats, "positive");
    bad("absurd.mha", header("2 2 99999999", "MET_FLOAT") + four_floats, "absurd");
    bad("overcap.mha", header("1000000 1000000 1000000", "MET_FLOAT") + four_floats, "memory cap");
    bad("overflowish.mha", header("1048576 1048576 1048576", "MET_DOUBLE") + four_floats, "memory cap");
    bad("type.mha", header("2 2 1", "MET_LONG_LONG") + four_floats, "ElementType");
    bad("notype.mha", "NDims = 3\nDimSize = 2 2 1\nElementDataFile = LOCAL\n" + four_floats, "ElementType");
    bad("nodims.mha", "NDims = 3\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" + four_floats, "DimSize");
    bad("ndims4.mha", "NDims = 4\nDimSize = 2 2 1 1\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n" + four_floats,
        "NDims");
    bad("unknown.mha", header("2 2 1", "MET_FLOAT", "FancyKey = 3\n") + four_floats, "unknown header key 'FancyKey'");
    bad("notag.mha", header("2 2 1", "MET_FLOAT", "0008|00G0 = CT\n") + four_floats, "unknown header key");
    bad("twice.mha", header("2 2 1", "MET_FLOAT", "Offset = 0 0 0\nOrigin = 1 1 1\n") + four_floats, "twice");
    bad("noeq.mha", header("2 2 1", "MET_FLOAT", "just words\n") + four_floats, "without '='");
    bad("badnum.mha", header("2 2 1", "MET_FLOAT", "ElementSpacing = 1 1.0.0 1\n") + four_floats, "bad number");
    bad("nanspacing.mha", header("2 2 1", "MET_FLOAT", "ElementSpacing = 1 nan 1\n") + four_floats, "non-finite");
    bad("hugespacing.mha", header("2 2 1", "MET_FLOAT", "ElementSpacing = 1 1e999 1\n") + four_floats, "ElementSpacing");
    bad("negspacing.mha", header("2 2 1", "MET_FLOAT", "ElementSpacing = 1 -1 1\n") + four_floats, "positive");
    bad("matrix.mha", header("2 2 1", "MET_FLOAT", "TransformMatrix = 1 0 0 0 1 0\n") + four_floats, "9 numbers");
    bad("notrot.mha", header("2 2 1", "MET_FLOAT", "TransformMatrix = 2 0 0 0 1 0 0 0 1\n") + four_floats, "rotation");
    bad("shear.mha", header("2 2 1", "MET_FLOAT", "TransformMatrix = 1 0 0 0.5 1 0 0 0 1\n") + four_floats, "orthonormal");
    bad("channels.mha", header("2 2 1", "MET_FLOAT", "ElementNumberOfChannels = 3\n") + four_floats, "Channels");
    bad("ascii.mha",
        "NDims = 3\nBinaryData = False\nDimSize = 2 2 1\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n1 2 3 4",
        "ASCII");
    bad("list.mha", header("2 2 1", "MET_FLOAT", "", "LIST") + "a.raw\n", "not supported");
    bad("pattern.mha", header("2 2 1", "MET_FLOAT", "", "slice_%03d.raw 0 1 1") + "", "not supported");
    bad("nomsb.mha", header("2 2 1", "MET_FLOAT", "CompressedData = maybe\n") + four_floats, "True or False");
    bad("object.mha", header("2 2 1", "MET_FLOAT").replace(0, 19, "ObjectType = Mesh\n") + four_floats, "ObjectType");

    std::vector<float> nan_data = {1, std::numeric_limits<float>::quiet_NaN(), 3, 4};
    bad("nan.mha", header("2 2 1", "MET_FLOAT") + le_bytes(nan_data), "non-finite voxel");
    std::vector<float> inf_data = {1, 2, 3, std::numeric_limits<float>::infinity()};
    bad("inf.mha", header("2 2 1", "MET_FLOAT") + le_bytes(inf_data), "non-finite voxel");
    std::vector<double> big_double = {1, 2, 1e300, 4};  // finite double, Inf as float
    bad("bigdouble.mha", header("2 2 1", "MET_DOUBLE") + le_bytes(big_double), "non-finite voxel");
    MetaReadOptions allow;
    allow.allow_non_finite = true;
    EXPECT_TRUE(std::isnan(read_metaimage(dir + "/nan.mha", allow).data[1]));

    // zlib: garbage, truncated stream, too much and too little data, CompressedDataSize too large.
    const std::string z = zlib_compress(four_floats);
    bad("zgarbage.mha", header("2 2 1", "MET_FLOAT", "CompressedData = True\n") + std::string(40, 'q'), "zlib");
    bad("ztrunc.mha", header("2 2 1", "MET_FLOAT", "CompressedData = True\n") + z.substr(0, z.size() / 2), "truncated");
    bad("zshort.mha", header("2 3 1", "MET_FLOAT", "CompressedData = True\n") + z, "mismatch");
    bad("zlong.mha", header("2 1 1", "MET_FLOAT", "CompressedData = True\n") + z, "mismatch");
    bad("zsize.mha",
        header("2 2 1", "MET_FLOAT", "CompressedData = True\nCompressedDataSize = " + std::to_string(z.size() + 50) + "\n") + z,
        "truncated");
    bad("ztrail.mha", header("2 2 1", "MET_FLOAT", "CompressedData = True\n") + z + "junk", "after the end");
    // External raw: missing, truncated.
    write_file(dir + "/nodata.mhd", header("2 2 1", "MET_FLOAT", "", "nodata.raw"));
    expect_input_error([&] { read_metaimage(dir + "/nodata.mhd"); }, "nodata.raw", "cannot open");
    write_file(dir + "/short.raw", four_floats.substr(0, 15));
    write_file(dir + "/short.mhd", header("2 2 1", "MET_FLOAT", "", "short.raw"));
    expect_input_error([&] { read_metaimage(dir + "/short.mhd"); }, "short.raw", "truncated");
    write_file(dir + "/hs.raw", four_floats);
    write_file(dir + "/hs.mhd", header("2 2 1", "MET_FLOAT", "HeaderSize = 4000\n", "hs.raw"));
    expect_input_error([&] { read_metaimage(dir + "/hs.mhd"); }, "hs.raw", "HeaderSize");
}

TEST(MetaImage, WriterIsAtomicAndRejectsNaNForIntegerTypes) {
    const std::string dir = test::scratch_dir("mi_write");
    GridGeometry g;
    g.size = {2, 2, 1};
    VolumeF v(g, 1.0f);
    write_metaimage(dir + "/keep.mha", v, MetaElementType::Short, false);
    v.voxels[3] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(write_metaimage(dir + "/keep.mha", v, MetaElementType::Short, false), std::invalid_argument);
    // The earlier file is untouched and no temporary remains.
    EXPECT_EQ(read_metaimage(dir + "/keep.mha").data, (std::vector<float>{1, 1, 1, 1}));
    EXPECT_ANY_THROW(write_metaimage(dir + "/no/such/dir/x.mha", VolumeF(g, 0.0f), MetaElementType::Float, true));
    int files = 0;
    for (auto& e : fs::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos);
    }
    EXPECT_EQ(files, 1);
}
