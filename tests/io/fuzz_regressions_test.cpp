// Inputs the fuzzers of fuzz/ found (docs/robustness.md), kept as seeds of fuzz/corpus/: each must be refused
// with one InputError naming the file, without a crash, a sanitizer report or a leak of ours.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/memory_budget.h"
#include "io/projection_io.h"
#include "support/test_support.h"

namespace lt {
namespace {

std::string save(const std::string& dir, const std::string& name, const std::vector<std::uint8_t>& bytes) {
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    return path;
}

void expect_input_error(const std::string& path, const std::string& what,
                        std::size_t memory_cap_bytes = memory_budget_bytes()) {
    try {
        read_image_file(path, -1, memory_cap_bytes);
        ADD_FAILURE() << path << ": read without an error";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
}

// Every input below is kept as a seed of fuzz/corpus/projection_image/ (so CI's fuzz run replays
// it too) and read from there; byte 0 picks the extension there, as in fuzz/projection_image.cpp.
std::vector<std::uint8_t> corpus_file(const std::string& seed) {
    std::ifstream in(std::string(LT_SOURCE_DIR) + "/fuzz/corpus/projection_image/" + seed, std::ios::binary);
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!bytes.empty()) bytes.erase(bytes.begin());
    return bytes;
}

// fuzz/projection_image.cpp, 2026-12-16: a 4x3 16-bit grey PNG whose IDAT ends early. OIIO 2.4
// leaks 31 bytes inside its PNG reader here (libpng longjmps past a std::string; suppressed in
// scripts/lsan.supp as OIIO's); we must still refuse the file.
TEST(FuzzRegressions, PngWithTruncatedIdatIsRefused) {
    const std::vector<std::uint8_t> png = corpus_file("truncated-idat.png.3");
    ASSERT_FALSE(png.empty());
    const std::string dir = test::scratch_dir("fuzz_regressions");
    expect_input_error(save(dir, "truncated-idat.png", png), "cannot read pixels");
}

// fuzz/projection_image.cpp, 2026-12-16: a 368-byte EXR whose header declares an attribute of
// 1.8 GB; OpenEXR 3.1 allocated that before reading it. io/exr_header.cpp refuses it first.
TEST(FuzzRegressions, ExrAttributeLargerThanTheFileIsRefusedBeforeOpenExrAllocates) {
    const std::vector<std::uint8_t> exr = corpus_file("huge-attribute.exr.0");
    ASSERT_FALSE(exr.empty());
    const std::string dir = test::scratch_dir("fuzz_regressions_exr");
    expect_input_error(save(dir, "huge-attribute.exr", exr), "declares");
}

// CI, 2026-12-16: the size check above was walked around. A typed attribute (OpenEXR reads a
// fixed size by its type) declared another size, so our walk and OpenEXR's parted ways and
// OpenEXR allocated 1.6 GB for an opaque attribute we never saw.
TEST(FuzzRegressions, ExrTypedAttributeWithTheWrongSizeIsRefusedBeforeOpenExrAllocates) {
    const std::vector<std::uint8_t> exr = corpus_file("typed-size.exr.0");
    ASSERT_FALSE(exr.empty());
    expect_input_error(save(test::scratch_dir("fuzz_regressions_exr_typed"), "typed-size.exr", exr), "EXR attribute");
}

// 2026-12-16: an EXR header in a file named ".tif", then ".png". OIIO's ImageInput::open (and
// ::create given a file name) tries every other format when the extension's reader refuses a
// file, so these reached OpenEXR past the EXR check (run for ".exr" only) and OpenEXR allocated
// 1.6 GB. Only the reader the extension names may open a file: its own refusal is the message.
TEST(FuzzRegressions, AnExrHeaderUnderAnotherExtensionIsRefusedByThatExtensionsReader) {
    const std::string dir = test::scratch_dir("fuzz_regressions_exr_elsewhere");
    const std::vector<std::uint8_t> in_tif = corpus_file("exr-inside.tif.1"), in_png = corpus_file("exr-inside.png.3");
    ASSERT_FALSE(in_tif.empty());
    ASSERT_FALSE(in_png.empty());
    expect_input_error(save(dir, "exr-inside.tif", in_tif), "Not a TIFF");
    expect_input_error(save(dir, "exr-inside.png", in_png), "Not a PNG");
}

// CI, 2026-12-16, and replays of CI's run with the seeds in other orders: EXRs of one or two rows
// a few million pixels wide. OIIO's read_scanlines converts through strips of at least 64 rows
// whatever the height (1 GB), and OpenEXR sizes its decoders' buffers from the data window at
// open (1.4 GB). Refused before either allocates, under the fuzzers' cap of 256 MB.
TEST(FuzzRegressions, AFewVeryWideRowsAreRefusedBeforeOiioOrOpenExrAllocateTheirBuffers) {
    const std::string dir = test::scratch_dir("fuzz_regressions_exr_wide");
    const std::size_t fuzz_cap_bytes = std::size_t(256) << 20;
    for (const char* seed : {"wide-rows.exr.0", "wide-row.exr.0", "wide-window.exr.0"}) {
        const std::vector<std::uint8_t> exr = corpus_file(seed);
        ASSERT_FALSE(exr.empty()) << seed;
        expect_input_error(save(dir, std::string(seed) + ".exr", exr), "over the memory cap", fuzz_cap_bytes);
    }
}

// The checks above must not refuse a detector's frame: 2048 x 1536 floats read under the same cap.
TEST(FuzzRegressions, AFullDetectorFrameStillReadsUnderTheFuzzersCap) {
    ImageF frame{2048, 1536};
    for (std::size_t i = 0; i < frame.px.size(); ++i) frame.px[i] = float(i % 977);
    const std::string path = test::scratch_dir("fuzz_regressions_exr_frame") + "/frame.exr";
    write_exr(path, frame);
    const ImageF got = read_image_file(path, -1, std::size_t(256) << 20);
    ASSERT_EQ(got.width, frame.width);
    ASSERT_EQ(got.height, frame.height);
    EXPECT_EQ(got.px, frame.px);
}

}  // namespace
}  // namespace lt
