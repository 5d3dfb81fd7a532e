// Inputs the fuzzers of fuzz/ found (docs/robustness.md), kept as bytes: each must be refused
// with one InputError naming the file, without a crash, a sanitizer report or a leak of ours.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "core/errors.h"
#include "io/projection_io.h"
#include "support/test_support.h"

namespace lt {
namespace {

std::string save(const std::string& dir, const std::string& name, const std::vector<std::uint8_t>& bytes) {
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    return path;
}

void expect_input_error(const std::string& path, const std::string& what) {
    try {
        read_image_file(path);
        ADD_FAILURE() << path << ": read without an error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
}

// fuzz/projection_image.cpp, 2026-12-16: a 4x3 16-bit grey PNG whose IDAT ends early. OIIO 2.4
// leaks 31 bytes inside its PNG reader here (libpng longjmps past a std::string; suppressed in
// scripts/lsan.supp as OIIO's); we must still refuse the file.
TEST(FuzzRegressions, PngWithTruncatedIdatIsRefused) {
    const std::vector<std::uint8_t> png = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52,
    0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x03, 0x10, 0x00, 0x00, 0x00, 0x00, 0xc1, 0x0f, 0x2d,
    0x59, 0x00, 0x00, 0x00, 0x09, 0x6f, 0x46, 0x46, 0x73, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0xda, 0x2a, 0xb6, 0xce, 0x00, 0xfa, 0xff, 0x1c, 0x49, 0x44, 0x41, 0x54, 0x08, 0x99,
    0x63, 0x98, 0xe3, 0xc0, 0xc0, 0xd8, 0xc0, 0xc4, 0xc0, 0xcc, 0xc8, 0xc0, 0x05, 0x64, 0x00, 0x21,
    0x0b, 0x84, 0xf1, 0xff, 0x25, 0x00, 0x1a, 0xdc, 0x02, 0xe9, 0x86, 0xae, 0x02, 0xc2, 0x00, 0x00,
    0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82,
    };
    const std::string dir = test::scratch_dir("fuzz_regressions");
    expect_input_error(save(dir, "truncated-idat.png", png), "cannot read pixels");
}

}  // namespace
}  // namespace lt
