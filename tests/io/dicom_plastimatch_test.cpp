// DICOM written by an independent tool: plastimatch turns a MetaImage CT and a structure-set
// image into a CT series and an RTSTRUCT (file names shuffled); we read them back and compare
// with the MetaImages: HU within 1, each structure's Dice >= 0.98.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/errors.h"
#include "io/case_inputs.h"
#include "support/dicom_fixture.h"
#include "io/metaimage.h"
#include "support/test_support.h"

namespace lt {
namespace {

double dice(const VolumeU8& a, const VolumeU8& b) {
    std::size_t na = 0, nb = 0, both = 0;
    for (std::size_t i = 0; i < a.voxels.size(); ++i) {
        na += a.voxels[i] != 0;
        nb += b.voxels[i] != 0;
        both += a.voxels[i] != 0 && b.voxels[i] != 0;
    }
    return na + nb == 0 ? 0.0 : 2.0 * double(both) / double(na + nb);
}

TEST(DicomPlastimatch, SeriesAndRtstructReadBackAsTheMetaImages) {
    const std::string dir = test::scratch_dir("dicom_plastimatch");
    GridGeometry g;
    g.size = {40, 32, 24};
    g.spacing_mm = {1.2, 0.9, 2.0};
    g.origin_mm = {-20.3, 15.1, -30.0};
    VolumeF ct(g);
    VolumeU8 gtv(g), lung(g), ss(g);
    for (int k = 0; k < 24; ++k)
        for (int j = 0; j < 32; ++j)
            for (int i = 0; i < 40; ++i) {
                ct.at(i, j, k) = float(-1000 + (i * 37 + j * 11 + k * 53) % 2500);
                const double e = std::pow((i - 20) / 8.5, 2) + std::pow((j - 16) / 6.5, 2) + std::pow((k - 12) / 5.5, 2);
                gtv.at(i, j, k) = e <= 1.0;
                lung.at(i, j, k) = i >= 5 && i < 35 && j >= 4 && j < 28 && k >= 3 && k < 20;
                ss.at(i, j, k) = std::uint8_t(gtv.at(i, j, k) | (lung.at(i, j, k) << 1));  // one bit per structure
            }
    write_metaimage(dir + "/ct.mha", ct, MetaElementType::Short, false);
    write_metaimage(dir + "/ss.mha", ss, false);
    {
        std::ofstream list(dir + "/ss_list.txt");
        list << "0|255 0 0|GTV\n1|0 255 0|Lung L\n";  // plastimatch's "bit|colour|name"
    }
    const std::string rs = test::dcm::plastimatch_dicom(dir + "/ct.mha", dir + "/ss.mha", dir + "/ss_list.txt",
                                                        dir + "/dicom", "--patient-id QA-007 --series-description 'Thorax plan'");

    CaseInfo info;
    const VolumeF read = read_ct_input(dir + "/dicom", "", &info);
    EXPECT_EQ(info.patient_id, "QA-007");
    EXPECT_EQ(info.series_description, "Thorax plan");
    ASSERT_TRUE(read.grid.same_grid(g, 1e-3)) << "origin " << read.grid.origin_mm.x << "," << read.grid.origin_mm.y
                                              << "," << read.grid.origin_mm.z;
    double max_diff = 0.0;
    for (std::size_t i = 0; i < ct.voxels.size(); ++i)
        max_diff = std::max(max_diff, double(std::abs(read.voxels[i] - ct.voxels[i])));
    EXPECT_LE(max_diff, 1.0);

    const double d_gtv = dice(read_tumor_input(rs, "gtv", read, info), gtv);
    const double d_lung = dice(read_tumor_input(rs, "LUNG L", read, info), lung);
    EXPECT_GE(d_gtv, 0.98);
    EXPECT_GE(d_lung, 0.98);
    RecordProperty("dice_gtv", std::to_string(d_gtv));
    RecordProperty("dice_lung", std::to_string(d_lung));
}

}  // namespace
}  // namespace lt
