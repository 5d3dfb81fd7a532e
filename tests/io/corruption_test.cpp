// Corrupted inputs: random byte damage to valid files must give a result or an InputError,
// never another exception or a crash (deterministic seeds, small files, fast).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "support/test_support.h"

using namespace lt;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void spit(const std::string& path, const std::string& s) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(s.data(), std::streamsize(s.size()));
}

// Damages `original` in one of three ways: flip bytes, truncate, or insert a random byte.
std::string damage(const std::string& original, std::mt19937& rng, std::size_t limit) {
    std::string s = original;
    std::uniform_int_distribution<int> kind(0, 2), byte(0, 255);
    const std::size_t span = std::min(limit, s.size());
    std::uniform_int_distribution<std::size_t> pos(0, span - 1);
    switch (kind(rng)) {
        case 0:
            for (int k = 0; k < 3; ++k) s[pos(rng)] = char(byte(rng));
            break;
        case 1: s.resize(pos(rng)); break;
        default: {
            // Two statements: a call's arguments are evaluated in an unspecified order.
            const std::size_t at = pos(rng);
            s.insert(s.begin() + std::ptrdiff_t(at), char(byte(rng)));
            break;
        }
    }
    return s;
}

// Reads with `read`; counts how often the damage was detected. Anything but InputError fails.
template <class Fn>
int survive(const std::string& path, const std::string& original, std::size_t limit, int rounds, unsigned seed, Fn&& read) {
    std::mt19937 rng(seed);
    int errors = 0;
    for (int r = 0; r < rounds; ++r) {
        spit(path, damage(original, rng, limit));
        try {
            read();
        } catch (const InputError& e) {
            ++errors;
            EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
        } catch (const std::exception& e) {
            ADD_FAILURE() << "round " << r << ": unexpected " << typeid(e).name() << ": " << e.what();
        }
    }
    return errors;
}

}  // namespace

TEST(Corruption, MetaImageHeadersAndData) {
    const std::string dir = test::scratch_dir("corrupt_mi");
    GridGeometry g;
    g.size = {6, 5, 4};
    g.spacing_mm = {0.5, 0.5, 2.0};
    VolumeF v(g);
    for (std::size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = float(i % 97) - 40.0f;
    for (bool compress : {false, true}) {
        const std::string src = dir + (compress ? "/z.mha" : "/r.mha");
        write_metaimage(src, v, MetaElementType::Short, compress);
        const std::string original = slurp(src);
        const std::string path = dir + "/damaged.mha";
        // Damage the header (first ~300 bytes) and anywhere.
        int e1 = survive(path, original, 300, 120, 7u + compress, [&] { read_metaimage(path); });
        int e2 = survive(path, original, original.size(), 80, 11u + compress, [&] { read_metaimage(path); });
        int e3 = survive(path, original, original.size(), 40, 13u + compress, [&] { read_metaimage_slice(path, 2); });
        // Most damage must be noticed (truncation and header damage nearly always are).
        EXPECT_GT(e1, 60) << compress;
        EXPECT_GT(e2 + e3, 30) << compress;
    }
}

TEST(Corruption, GeometryJsonAndGroundTruth) {
    const std::string dir = test::scratch_dir("corrupt_text");
    CbctGeometry g;
    g.detector = {64, 48, 0.8, 0.8};
    for (int i = 0; i < 4; ++i) {
        ProjectionEntry e;
        e.file = "p" + std::to_string(i) + ".exr";
        e.angle_deg = 90.0 - i;
        e.time_s = 0.2 * i;
        g.projections.push_back(e);
    }
    write_geometry_json(dir + "/g.json", g);
    const std::string gj = slurp(dir + "/g.json");
    int eg = survive(dir + "/bad.json", gj, gj.size(), 150, 5u, [&] { read_geometry_json(dir + "/bad.json"); });
    EXPECT_GT(eg, 75);

    std::vector<GroundTruthRow> rows(5);
    for (int i = 0; i < 5; ++i) rows[std::size_t(i)].index = i, rows[std::size_t(i)].u_px = 10.5 * i;
    write_groundtruth_csv(dir + "/gt.csv", rows);
    const std::string gt = slurp(dir + "/gt.csv");
    survive(dir + "/bad.csv", gt, gt.size(), 100, 9u, [&] { read_groundtruth_csv(dir + "/bad.csv"); });
}

TEST(Corruption, ProjectionImages) {
    const std::string dir = test::scratch_dir("corrupt_img");
    ImageF img(32, 24);
    for (std::size_t i = 0; i < img.px.size(); ++i) img.px[i] = float(i % 13) * 0.25f;
    write_exr(dir + "/p.exr", img);
    const std::string exr = slurp(dir + "/p.exr");
    survive(dir + "/bad.exr", exr, exr.size(), 100, 3u, [&] { read_image_file(dir + "/bad.exr"); });
    const float px[6] = {1, 2, 3, 4, 5, 6};
    const std::string pfm = "Pf\n3 2\n-1.0\n" + std::string(reinterpret_cast<const char*>(px), sizeof px);
    survive(dir + "/bad.pfm", pfm, pfm.size(), 100, 4u, [&] { read_image_file(dir + "/bad.pfm"); });
}
