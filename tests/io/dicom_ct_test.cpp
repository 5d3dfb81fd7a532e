// The DICOM CT series reader on series built byte by byte (tests/support/dicom_fixture.h): values,
// geometry for HFS/FFS/HFP/FFP, ordering by position, several series, the refusals (tilt,
// uneven spacing, missing slices) and bad files (magic, truncation, sizes, missing tags, memory).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <random>

#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/dicom_ct.h"
#include "io/geometry_json.h"
#include "io/vendor_writers.h"  // test::input_error
#include "support/dicom_fixture.h"
#include "io/metaimage.h"
#include "support/test_support.h"

namespace lt {
namespace {

namespace fs = std::filesystem;
using test::dcm::CtSlice;

// World position -> a distinct integer (positions are whole mm in these fixtures).
int encode(const glm::dvec3& p) {
    return int(std::lround(p.x)) + 32 * int(std::lround(p.y)) + 1024 * int(std::lround(p.z));
}

// n slices along the normal of `orientation`, 1 mm pixels, `gap_mm` apart, each pixel holding
// encode(its centre), InstanceNumber running against the position.
std::vector<CtSlice> series(int n, const std::vector<double>& orientation, const glm::dvec3& first, double gap_mm = 2.0,
                            int rows = 4, int cols = 5) {
    const glm::dvec3 r{orientation[0], orientation[1], orientation[2]}, c{orientation[3], orientation[4], orientation[5]};
    const glm::dvec3 normal = glm::cross(r, c);
    std::vector<CtSlice> out;
    for (int k = 0; k < n; ++k) {
        CtSlice s;
        s.rows = rows;
        s.cols = cols;
        s.orientation = orientation;
        s.position = first + double(k) * gap_mm * normal;
        s.instance_number = n - k;
        s.sop_instance_uid = "1.2.826.0.1.3680043.9.7777.3." + std::to_string(k + 1);
        for (int j = 0; j < rows; ++j)
            for (int i = 0; i < cols; ++i) s.pixels.push_back(std::int16_t(encode(s.position + double(i) * r + double(j) * c)));
        out.push_back(s);
    }
    return out;
}

// Writes the slices under shuffled names (neither the name order nor InstanceNumber is the
// position order).
void write_series(const std::string& dir, const std::vector<CtSlice>& slices, unsigned seed = 7,
                  const std::string& ts = test::dcm::kExplicitLittle, const std::string& prefix = "") {
    std::vector<int> names(slices.size());
    for (std::size_t i = 0; i < names.size(); ++i) names[i] = int(i);
    std::shuffle(names.begin(), names.end(), std::mt19937(seed));
    for (std::size_t i = 0; i < slices.size(); ++i)
        test::dcm::write_bytes(dir + "/" + prefix + "IM" + std::to_string(names[i]),
                               test::dcm::part10(test::dcm::ct_slice_dataset(slices[i]), ts));
}

const std::vector<double> kHfs{1, 0, 0, 0, 1, 0}, kFfs{-1, 0, 0, 0, 1, 0}, kHfp{-1, 0, 0, 0, -1, 0}, kFfp{1, 0, 0, 0, -1, 0};

TEST(DicomCt, ByteLevelSeriesIsReadWithRescaleAndSpacing) {
    for (const char* ts : {test::dcm::kExplicitLittle, test::dcm::kImplicitLittle}) {
        const std::string dir = test::scratch_dir("dicom_ct_bytes");
        std::vector<CtSlice> sl = series(3, kHfs, {-12.0, 3.0, -4.0}, 2.5);
        for (CtSlice& s : sl) {
            s.row_spacing_mm = 0.8;
            s.col_spacing_mm = 0.7;
            s.slope = 2.0;
            s.intercept = -1024.0;
        }
        write_series(dir, sl, 3, ts);
        CaseInfo info;
        const VolumeF ct = read_ct_input(dir, "", &info);
        EXPECT_EQ(info.patient_id, "PHANTOM-01");
        EXPECT_EQ(info.series_description, "Planning CT");
        EXPECT_EQ(info.frame_of_reference_uid, "1.2.826.0.1.3680043.9.7777.2");
        ASSERT_EQ(ct.grid.size, (std::array<int, 3>{5, 4, 3}));
        EXPECT_NEAR(ct.grid.spacing_mm.x, 0.7, 1e-9);  // PixelSpacing is (row spacing, column spacing)
        EXPECT_NEAR(ct.grid.spacing_mm.y, 0.8, 1e-9);
        EXPECT_NEAR(ct.grid.spacing_mm.z, 2.5, 1e-9);
        EXPECT_NEAR(glm::length(ct.grid.origin_mm - glm::dvec3(-12.0, 3.0, -4.0)), 0.0, 1e-9);
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 5; ++i) {
                    const glm::dvec3 p = glm::dvec3(-12.0, 3.0, -4.0 + 2.5 * k) + glm::dvec3(i, j, 0);
                    EXPECT_EQ(ct.at(i, j, k), float(2 * encode(p) - 1024)) << ts << " " << i << "," << j << "," << k;
                }
    }
}

// What the window title shows: the patient ID and the series description, escaped.
TEST(DicomCt, CaseTitleShowsPatientIdAndSeriesDescriptionOnly) {
    EXPECT_EQ(case_title(CaseInfo{"PHANTOM-01", "Planning CT", "1.2.3"}), "PHANTOM-01 - Planning CT");
    EXPECT_EQ(case_title(CaseInfo{"", "Planning CT", ""}), "Planning CT");
    EXPECT_EQ(case_title(CaseInfo{}), "");
    const std::string t = case_title(CaseInfo{"P1", "CT\x1b[2J", ""});
    EXPECT_EQ(t.find('\x1b'), std::string::npos) << t;
}

// 12 bits stored in 16: the bits above BitsStored (overlays, garbage) are not part of the value,
// and a signed 12-bit value carries its sign in bit 11.
TEST(DicomCt, BitsStoredMasksAndSignExtends) {
    for (const bool is_signed : {false, true}) {
        const std::string dir = test::scratch_dir("dicom_ct_bits_stored");
        std::vector<CtSlice> sl = series(2, kHfs, {0, 0, 0});
        const std::uint16_t words[4] = {0xf123, 0x0fff, 0x0800, 0xa7ff};
        for (CtSlice& s : sl) {
            s.bits_stored = 12;
            s.is_signed = is_signed;
            for (std::size_t i = 0; i < s.pixels.size(); ++i) s.pixels[i] = std::int16_t(words[i % 4]);
        }
        write_series(dir, sl);
        const VolumeF ct = read_ct_input(dir);
        const float expect_unsigned[4] = {0x123, 0xfff, 0x800, 0x7ff}, expect_signed[4] = {0x123, -1, -2048, 2047};
        for (int i = 0; i < 4; ++i) EXPECT_EQ(ct.voxels[std::size_t(i)], (is_signed ? expect_signed : expect_unsigned)[i]) << i;
    }
}

// RLE, JPEG lossless and JPEG-LS lossless (compressed by DCMTK's command-line tools from the
// byte-level files) decode to the same HU as the uncompressed series.
TEST(DicomCt, LosslessCompressedSeriesReadAsTheUncompressedOne) {
    const std::string plain = test::scratch_dir("dicom_ct_plain");
    std::vector<CtSlice> sl = series(3, kHfs, {-7.0, 4.0, -3.0}, 2.0, 6, 7);
    for (CtSlice& s : sl) s.intercept = -1024.0;
    write_series(plain, sl);
    const VolumeF ref = read_ct_input(plain);
    for (const char* tool : {"dcmcrle", "dcmcjpeg", "dcmcjpls"}) {
        const std::string dir = test::scratch_dir(std::string("dicom_ct_") + tool);
        for (const auto& e : fs::directory_iterator(plain)) {
            const std::string cmd = std::string(tool) + " '" + e.path().string() + "' '" + dir + "/" +
                                    e.path().filename().string() + "' 2>&1";
            ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
        }
        const VolumeF ct = read_ct_input(dir);
        EXPECT_TRUE(ct.grid.same_grid(ref.grid, 1e-9)) << tool;
        EXPECT_EQ(ct.voxels, ref.voxels) << tool;
    }
}

TEST(DicomCt, UndecodableCompressedPixelDataIsRefused) {
    const std::string dir = test::scratch_dir("dicom_ct_compressed");
    const std::vector<CtSlice> sl = series(2, kHfs, {0, 0, 0});
    for (std::size_t k = 0; k < sl.size(); ++k) {
        test::dcm::DataSet d = test::dcm::ct_slice_dataset(sl[k]);
        d.encapsulated(0x7fe0, 0x0010, std::string("\xff\xd8\xff\xc3 not really a JPEG stream", 32));
        test::dcm::write_bytes(dir + "/IM" + std::to_string(k), test::dcm::part10(d, test::dcm::kJpegLossless));
    }
    const std::string msg = test::input_error([&] { read_ct_input(dir); });
    EXPECT_NE(msg.find("cannot decode the compressed pixel data (transfer syntax 'JPEG Lossless"), std::string::npos) << msg;
    EXPECT_NE(msg.find("IM0: "), std::string::npos) << msg;
}

TEST(DicomCt, PatientPositionsMapVoxelsToTheirLpsPositions) {
    const std::pair<const char*, std::vector<double>> cases[] = {{"HFS", kHfs}, {"FFS", kFfs}, {"HFP", kHfp}, {"FFP", kFfp}};
    for (const auto& [name, iop] : cases) {
        const std::string dir = test::scratch_dir(std::string("dicom_ct_orient_") + name);
        write_series(dir, series(4, iop, {3.0, -2.0, 5.0}, 2.0), 11);
        const VolumeF ct = read_ct_input(dir);
        ASSERT_EQ(ct.grid.size, (std::array<int, 3>{5, 4, 4})) << name;
        const glm::dvec3 r{iop[0], iop[1], iop[2]}, c{iop[3], iop[4], iop[5]};
        EXPECT_NEAR(glm::length(ct.grid.direction[0] - r), 0.0, 1e-9) << name;
        EXPECT_NEAR(glm::length(ct.grid.direction[1] - c), 0.0, 1e-9) << name;
        EXPECT_NEAR(glm::length(ct.grid.direction[2] - glm::cross(r, c)), 0.0, 1e-9) << name;
        int wrong = 0;
        for (int k = 0; k < 4; ++k)
            for (int j = 0; j < 4; ++j)
                for (int i = 0; i < 5; ++i)
                    if (ct.at(i, j, k) != float(encode(ct.grid.index_to_world(glm::dvec3(i, j, k))))) ++wrong;
        EXPECT_EQ(wrong, 0) << name << ": voxels whose world position is not the one written";
    }
    // FFS stacks toward the feet: k runs to -z, so the first slice is the most superior.
    const std::string dir = test::scratch_dir("dicom_ct_orient_ffs_order");
    write_series(dir, series(4, kFfs, {3.0, -2.0, 5.0}, 2.0), 5);
    const VolumeF ct = read_ct_input(dir);
    EXPECT_NEAR(ct.grid.origin_mm.z, 5.0, 1e-9);
    EXPECT_NEAR(ct.grid.index_to_world(glm::dvec3(0, 0, 3)).z, -1.0, 1e-9);
}

TEST(DicomCt, SeveralSeriesAreListedAndOneIsChosenBySeriesUid) {
    const std::string dir = test::scratch_dir("dicom_ct_two_series");
    std::vector<CtSlice> a = series(3, kHfs, {0, 0, 0}), b = series(2, kHfs, {0, 0, 0}, 3.0);
    for (CtSlice& s : b) {
        s.series_uid = "1.2.826.0.1.3680043.9.7777.1.2";
        s.description = "Thorax 3mm";
        s.sop_instance_uid += ".2";
    }
    write_series(dir, a, 1, test::dcm::kExplicitLittle, "a");
    write_series(dir, b, 2, test::dcm::kExplicitLittle, "b");
    const std::string msg = test::input_error([&] { read_ct_input(dir); });
    EXPECT_NE(msg.find("--series"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1.2.826.0.1.3680043.9.7777.1 'Planning CT' (3 slices)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1.2.826.0.1.3680043.9.7777.1.2 'Thorax 3mm' (2 slices)"), std::string::npos) << msg;
    EXPECT_EQ(read_ct_input(dir, "1.2.826.0.1.3680043.9.7777.1.2").grid.size[2], 2);
    EXPECT_EQ(read_ct_input(dir, "1.2.826.0.1.3680043.9.7777.1").grid.size[2], 3);
    const std::string unknown = test::input_error([&] { read_ct_input(dir, "9.9.9"); });
    EXPECT_NE(unknown.find("no CT series with SeriesInstanceUID 9.9.9"), std::string::npos) << unknown;
}

// The commands take --series (here drr; track and view read the CT through the same call).
TEST(DicomCt, DrrAsksForSeriesAndTakesIt) {
    const std::string dir = test::scratch_dir("dicom_ct_drr_series");
    std::vector<CtSlice> a = series(3, kHfs, {0, 0, 0}), b = series(2, kHfs, {0, 0, 0}, 3.0);
    for (CtSlice& s : b) {
        s.series_uid = "1.2.826.0.1.3680043.9.7777.1.2";
        s.sop_instance_uid += ".2";
    }
    write_series(dir, a, 1, test::dcm::kExplicitLittle, "a");
    write_series(dir, b, 2, test::dcm::kExplicitLittle, "b");
    const std::string geometry = test::scratch_dir("dicom_ct_drr_series_geo") + "/geometry.json";
    write_geometry_json(geometry, test::stack_geometry(16, 12, 1, "unused.mha"));
    const std::string out = test::scratch_dir("dicom_ct_drr_series_out");
    const test::RunResult asked = test::run_lungtrack("drr --ct " + dir + " --geometry " + geometry + " --out " + out);
    EXPECT_EQ(asked.exit_status, 2) << asked.output;
    EXPECT_NE(asked.output.find("choose one with --series UID"), std::string::npos) << asked.output;
    const test::RunResult chosen = test::run_lungtrack("drr --ct " + dir + " --series 1.2.826.0.1.3680043.9.7777.1.2 --geometry " +
                                                       geometry + " --out " + out);
    EXPECT_EQ(chosen.exit_status, 0) << chosen.output;
}

TEST(DicomCt, TiltUnevenSpacingAndMissingSlicesAreRefusedByName) {
    struct Case {
        const char* name;
        std::vector<double> z;
        double shear_y_per_mm;
        std::optional<double> tilt_deg;
        const char* expected;
    };
    const Case cases[] = {
        {"tilt_tag", {0, 2, 4, 6}, 0.0, 15.0, "gantry tilt of 15.000 deg"},
        {"tilt_sheared", {0, 2, 4, 6}, std::tan(10.0 * M_PI / 180.0), std::nullopt, "gantry tilt: the slice positions"},
        // 0.3 deg: 0.01 mm a step (DS rounding could do that), 0.31 mm over the stack.
        {"tilt_small", {0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42, 44, 46, 48, 50, 52, 54, 56, 58, 60},
         std::tan(0.3 * M_PI / 180.0), std::nullopt, "gantry tilt: the slice positions"},
        {"uneven", {0, 2, 4, 6.5, 8.5}, 0.0, std::nullopt, "uneven slice spacing: a gap of 2.500 mm"},
        {"missing", {0, 2, 4, 8, 10}, 0.0, std::nullopt, "missing slices: 1 slice(s) missing"},
        {"missing_of_three", {0, 2, 6}, 0.0, std::nullopt, "missing slices: 1 slice(s) missing between 2.000 and 6.000"},
        {"duplicate", {0, 2, 2, 4}, 0.0, std::nullopt, "two slices at the same position"},
    };
    for (const Case& c : cases) {
        const std::string dir = test::scratch_dir(std::string("dicom_ct_refused_") + c.name);
        std::vector<CtSlice> sl = series(int(c.z.size()), kHfs, {0, 0, 0});
        for (std::size_t k = 0; k < sl.size(); ++k) {
            sl[k].position = {0.0, c.shear_y_per_mm * c.z[k], c.z[k]};
            sl[k].tilt_deg = c.tilt_deg;
        }
        write_series(dir, sl);
        const std::string msg = test::input_error([&] { read_ct_input(dir); });
        EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << msg;
    }
}

TEST(DicomCt, SeriesBesideAnRtstructADicomdirAndAScoutIsRead) {
    const std::string dir = test::scratch_dir("dicom_ct_with_rtstruct");
    write_series(dir, series(3, kHfs, {0, 0, 0}));
    test::dcm::write_bytes(dir + "/RS1", test::dcm::part10(test::dcm::rtstruct_dataset({})));
    // A DICOMDIR names its SOP class only in the meta header.
    test::dcm::write_bytes(dir + "/DICOMDIR", test::dcm::part10(test::dcm::DataSet().str(0x0004, 0x1130, "CS", "FILESET"),
                                                               test::dcm::kExplicitLittle, "1.2.840.10008.1.3.10"));
    // The scout, in the CT's series, with another orientation and size.
    CtSlice scout = series(1, {0, 1, 0, 0, 0, -1}, {0, -50, 100}, 1.0, 3, 6)[0];
    scout.image_type = "ORIGINAL\\PRIMARY\\LOCALIZER";
    scout.sop_instance_uid += ".99";
    test::dcm::write_bytes(dir + "/SCOUT", test::dcm::part10(test::dcm::ct_slice_dataset(scout)));
    EXPECT_EQ(read_ct_input(dir).grid.size[2], 3);
    const std::string only_rs = test::scratch_dir("dicom_ct_only_rtstruct");
    test::dcm::write_bytes(only_rs + "/RS1", test::dcm::part10(test::dcm::rtstruct_dataset({})));
    const std::string msg = test::input_error([&] { read_ct_input(only_rs); });
    EXPECT_NE(msg.find("no DICOM CT image in the folder (found 1 RTSTRUCT)"), std::string::npos) << msg;
}

// ---- bad files: one InputError naming the file, no crash, no huge allocation ----

std::string bad_series_error(const std::string& name, const std::function<void(std::vector<CtSlice>&)>& edit_slices,
                             const std::function<void(const std::string& file)>& edit_file = {}) {
    const std::string dir = test::scratch_dir("dicom_ct_bad_" + name);
    std::vector<CtSlice> sl = series(3, kHfs, {0, 0, 0});
    if (edit_slices) edit_slices(sl);
    for (std::size_t k = 0; k < sl.size(); ++k)
        test::dcm::write_bytes(dir + "/IM" + std::to_string(k), test::dcm::part10(test::dcm::ct_slice_dataset(sl[k])));
    if (edit_file) edit_file(dir + "/IM1");
    return test::input_error([&] { read_ct_input(dir); });
}

std::string read_all(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(DicomCt, BadFilesAreRefusedNamingTheFile) {
    {  // wrong magic
        const std::string msg = bad_series_error("magic", {}, [](const std::string& f) {
            std::string b = read_all(f);
            b[129] = 'X';
            test::dcm::write_bytes(f, b);
        });
        EXPECT_NE(msg.find("IM1: not a DICOM file"), std::string::npos) << msg;
    }
    for (const std::size_t keep : {std::size_t(150), std::size_t(400)}) {  // truncated in the header or the meta group
        const std::string msg = bad_series_error("truncated_" + std::to_string(keep), {}, [keep](const std::string& f) {
            test::dcm::write_bytes(f, read_all(f).substr(0, keep));
        });
        EXPECT_NE(msg.find("IM1: "), std::string::npos) << keep << ": " << msg;
    }
    {  // truncated inside the pixel data
        const std::string msg = bad_series_error("truncated_pixels", {}, [](const std::string& f) {
            const std::string b = read_all(f);
            test::dcm::write_bytes(f, b.substr(0, b.size() - 7));
        });
        EXPECT_NE(msg.find("IM1: "), std::string::npos) << msg;
    }
    {  // Rows x Columns x BitsAllocated against the PixelData length
        const std::string msg = bad_series_error("sizes", [](std::vector<CtSlice>& sl) { sl[1].pixels.resize(15); });
        EXPECT_NE(msg.find("IM1: PixelData holds 30 bytes, but Rows x Columns x BitsAllocated (4 x 5 x 16) needs 40"),
                  std::string::npos)
            << msg;
    }
    {  // a required tag missing
        const std::string dir = test::scratch_dir("dicom_ct_bad_missing_tag");
        const std::vector<CtSlice> sl = series(3, kHfs, {0, 0, 0});
        for (std::size_t k = 0; k < sl.size(); ++k) {
            test::dcm::DataSet d = test::dcm::ct_slice_dataset(sl[k]);
            if (k == 2) d.remove(0x0020, 0x0032);
            test::dcm::write_bytes(dir + "/IM" + std::to_string(k), test::dcm::part10(d));
        }
        const std::string msg = test::input_error([&] { read_ct_input(dir); });
        EXPECT_NE(msg.find("IM2: missing required tag ImagePositionPatient (0020,0032)"), std::string::npos) << msg;
    }
    {  // a rescale slope that is not a number
        const std::string msg = bad_series_error("nan", [](std::vector<CtSlice>& sl) { sl[1].slope = NAN; });
        EXPECT_NE(msg.find("IM1: RescaleSlope (0028,1053)"), std::string::npos) << msg;
    }
    {  // absurd dimensions: refused before allocating 65535^2 x 3 floats
        const std::string msg = bad_series_error("huge", [](std::vector<CtSlice>& sl) {
            for (CtSlice& s : sl) s.rows = s.cols = 65535;
        });
        EXPECT_NE(msg.find("over the memory cap"), std::string::npos) << msg;
    }
    {  // the cap is the caller's
        const std::string dir = test::scratch_dir("dicom_ct_cap");
        write_series(dir, series(3, kHfs, {0, 0, 0}));
        const std::string msg = test::input_error([&] { read_dicom_ct(dir, "", 100); });
        EXPECT_NE(msg.find("needs"), std::string::npos) << msg;
    }
    {  // a single DICOM file instead of its folder
        const std::string dir = test::scratch_dir("dicom_ct_single_file");
        write_series(dir, series(2, kHfs, {0, 0, 0}));
        const std::string msg = test::input_error([&] { read_ct_input(dir + "/IM0"); });
        EXPECT_NE(msg.find("give --ct the folder"), std::string::npos) << msg;
    }
}

TEST(DicomCt, ConvertWritesTheSeriesAsMetaImageAndBadInputExitsTwo) {
    const std::string dir = test::scratch_dir("dicom_ct_convert_in");
    write_series(dir, series(3, kFfs, {3.0, -2.0, 5.0}));
    const std::string out = test::scratch_dir("dicom_ct_convert_out");
    const test::RunResult r = test::run_lungtrack("convert --ct " + dir + " --out " + out);
    ASSERT_EQ(r.exit_status, 0) << r.output;
    const VolumeF a = read_ct_input(dir), b = read_ct_hu(out + "/ct.mha");
    EXPECT_TRUE(a.grid.same_grid(b.grid, 1e-6));
    EXPECT_EQ(a.voxels, b.voxels);

    std::vector<CtSlice> sl = series(3, kHfs, {0, 0, 0});
    sl[2].pixels.resize(3);
    const std::string bad = test::scratch_dir("dicom_ct_convert_bad");
    write_series(bad, sl, 9);
    const std::string out2 = test::scratch_dir("dicom_ct_convert_bad_out");
    fs::remove_all(out2);
    const test::RunResult rb = test::run_lungtrack("convert --ct " + bad + " --out " + out2);
    EXPECT_EQ(rb.exit_status, 2) << rb.output;
    EXPECT_EQ(std::count(rb.output.begin(), rb.output.end(), '\n'), 1) << rb.output;
    EXPECT_NE(rb.output.find("PixelData holds 6 bytes"), std::string::npos) << rb.output;
    EXPECT_FALSE(fs::exists(out2 + "/ct.mha"));
}

}  // namespace
}  // namespace lt
