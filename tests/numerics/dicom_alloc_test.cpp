// DICOM headers that claim absurd sizes are refused before the memory is taken: the peak heap
// while reading them stays small (heap probe of alloc_probe.cpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "core/errors.h"
#include "io/case_inputs.h"
#include "io/rtstruct.h"
#include "numerics/numerics_support.h"
#include "support/dicom_fixture.h"
#include "support/test_support.h"

namespace lt {
namespace {

constexpr std::size_t kSmallPeakBytes = std::size_t(64) << 20;

// An element of VR OB/OW that claims `length` bytes, followed by only a few.
std::string huge_element(std::uint16_t g, std::uint16_t e, const char* vr, std::uint32_t length) {
    std::string b;
    for (std::uint16_t v : {g, e}) b += char(v & 0xff), b += char(v >> 8);
    b += vr;
    b += std::string(2, '\0');
    for (int i = 0; i < 4; ++i) b += char((length >> (8 * i)) & 0xff);
    return b + std::string(16, 'x');
}

template <class F>
std::size_t peak_of_refused(F&& f) {
    numerics::heap_reset_peak();
    const std::size_t before = numerics::heap_live_bytes();
    bool refused = false;
    std::string message;
    try {
        f();
    } catch (const InputError& e) {
        refused = true;
        message = e.what();
    }
    EXPECT_TRUE(refused);
    if (refused) std::printf("refused: %s\n", message.c_str());
    return numerics::heap_peak_bytes() - before;
}

TEST(DicomAlloc, AbsurdRowsAndColumnsAreRefusedBeforeAllocating) {
    const std::string dir = test::scratch_dir("dicom_alloc_rows");
    for (int k = 0; k < 3; ++k) {
        test::dcm::CtSlice s;
        s.rows = s.cols = 65535;  // 48 GiB of float voxels for three slices
        s.position = {0.0, 0.0, 2.0 * k};
        s.pixels.assign(20, 0);
        s.sop_instance_uid += "." + std::to_string(k);
        test::dcm::write_bytes(dir + "/IM" + std::to_string(k), test::dcm::part10(test::dcm::ct_slice_dataset(s)));
    }
    const std::size_t peak = peak_of_refused([&] { read_ct_input(dir); });
    EXPECT_LT(peak, kSmallPeakBytes) << peak;
}

TEST(DicomAlloc, PixelDataLongerThanTheFileIsRefusedBeforeAllocating) {
    const std::string dir = test::scratch_dir("dicom_alloc_pixels");
    for (int k = 0; k < 3; ++k) {
        test::dcm::CtSlice s;
        s.position = {0.0, 0.0, 2.0 * k};
        s.pixels.assign(20, 0);
        s.sop_instance_uid += "." + std::to_string(k);
        test::dcm::DataSet d = test::dcm::ct_slice_dataset(s);
        if (k == 1) d.remove(0x7fe0, 0x0010);
        std::string bytes = test::dcm::part10(d);
        if (k == 1) bytes += huge_element(0x7fe0, 0x0010, "OW", 0x7ffffff0u);  // 2 GiB claimed
        test::dcm::write_bytes(dir + "/IM" + std::to_string(k), bytes);
    }
    const std::size_t peak = peak_of_refused([&] { read_ct_input(dir); });
    EXPECT_LT(peak, kSmallPeakBytes) << peak;
}

TEST(DicomAlloc, RtstructElementLongerThanTheFileIsRefusedBeforeAllocating) {
    const std::string path = test::scratch_dir("dicom_alloc_rtstruct") + "/RS.dcm";
    test::dcm::Structure st;
    st.name = "GTV";
    test::dcm::Contour c;
    c.points = {{1, 1, 0}, {5, 1, 0}, {5, 5, 0}};
    st.contours.push_back(c);
    test::dcm::write_bytes(path, test::dcm::part10(test::dcm::rtstruct_dataset({st})) +
                                     huge_element(0x7fe1, 0x0010, "OB", 0x7ffffff0u));
    GridGeometry g;
    g.size = {8, 8, 2};
    const std::size_t peak = peak_of_refused([&] { read_rtstruct_mask(path, "GTV", g, st.frame_of_reference_uid); });
    EXPECT_LT(peak, kSmallPeakBytes) << peak;
}

}  // namespace
}  // namespace lt
