// Issue #11's "done means" for DICOM: the small phantom loaded from a plastimatch-written CT
// series + RTSTRUCT (shuffled file names) and from its MetaImages gives the same HU (max
// difference <= 1), the same tumour (Dice >= 0.98) and the same tracking (>= 99 % of the
// projections within 0.25 px); `convert` writes that case back as ct.mha + tumor.mha.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <unistd.h>

#include "io/case_inputs.h"
#include "support/dicom_fixture.h"
#include "io/metaimage.h"
#include "support/test_support.h"

namespace lt {
namespace {

// (u_px, v_px) per projection index from track.csv.
std::map<int, std::pair<double, double>> track_positions(const std::string& path) {
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);
    std::vector<std::string> header;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) header.push_back(line);
    auto column = [&](const std::string& name) {
        for (std::size_t c = 0; c < header.size(); ++c)
            if (header[c] == name) return c;
        ADD_FAILURE() << path << ": no column " << name;
        return std::size_t(0);
    };
    const std::size_t ci = column("index"), cu = column("u_px"), cv = column("v_px");
    std::map<int, std::pair<double, double>> out;
    while (std::getline(f, line)) {
        std::vector<std::string> cells;
        for (std::stringstream ss(line); std::getline(ss, line, ',');) cells.push_back(line);
        if (cells.size() < header.size()) continue;
        out[std::stoi(cells[ci])] = {std::stod(cells[cu]), std::stod(cells[cv])};
    }
    return out;
}

std::size_t count(const VolumeU8& v) {
    return std::size_t(std::count_if(v.voxels.begin(), v.voxels.end(), [](std::uint8_t x) { return x != 0; }));
}

TEST(DicomTrackCli, PlastimatchSeriesTracksAsTheMetaImages) {
    const std::string d = test::scratch_dir("dicom_track_cli_" + std::to_string(getpid()));
    const test::RunResult synth = test::run_lungtrack("synth --preset small --out " + d);
    ASSERT_EQ(synth.exit_status, 0) << synth.output;
    {
        std::ofstream list(d + "/ss_list.txt");
        list << "0|255 0 0|GTV\n";
    }
    const std::string dcm = d + "/dicom";
    const std::string rs = test::dcm::plastimatch_dicom(d + "/ct.mha", d + "/tumor.mha", d + "/ss_list.txt", dcm,
                                                        "--patient-id SYN-1 --series-description 'small phantom'", 11);

    // HU and mask, as every command reads them.
    CaseInfo info;
    const VolumeF ct_dicom = read_ct_input(dcm, "", &info), ct_mha = read_ct_input(d + "/ct.mha");
    ASSERT_TRUE(ct_dicom.grid.same_grid(ct_mha.grid, 1e-3));
    double max_diff = 0.0;
    for (std::size_t i = 0; i < ct_mha.voxels.size(); ++i)
        max_diff = std::max(max_diff, double(std::abs(ct_dicom.voxels[i] - ct_mha.voxels[i])));
    EXPECT_LE(max_diff, 1.0);
    const VolumeU8 m_dicom = read_tumor_input(rs, "gtv", ct_dicom, info), m_mha = read_tumor_input(d + "/tumor.mha", "", ct_mha);
    std::size_t both = 0;
    for (std::size_t i = 0; i < m_mha.voxels.size(); ++i) both += m_dicom.voxels[i] != 0 && m_mha.voxels[i] != 0;
    const double dice = 2.0 * double(both) / double(count(m_dicom) + count(m_mha));
    EXPECT_GE(dice, 0.98);

    // The same tracking both ways.
    const std::string geometry = " --geometry " + d + "/geometry.json --quiet";
    const test::RunResult a =
        test::run_lungtrack("track --ct " + d + "/ct.mha --tumor " + d + "/tumor.mha" + geometry + " --out " + d + "/track_mha");
    ASSERT_EQ(a.exit_status, 0) << a.output;
    const test::RunResult b =
        test::run_lungtrack("track --ct " + dcm + " --tumor " + rs + " --structure GTV" + geometry + " --out " + d + "/track_dicom");
    ASSERT_EQ(b.exit_status, 0) << b.output;
    const auto pa = track_positions(d + "/track_mha/track.csv"), pb = track_positions(d + "/track_dicom/track.csv");
    ASSERT_EQ(pa.size(), 72u);
    ASSERT_EQ(pb.size(), pa.size());
    std::size_t close = 0;
    for (const auto& [index, uv] : pa) {
        const auto it = pb.find(index);
        if (it == pb.end()) continue;
        const double du = it->second.first - uv.first, dv = it->second.second - uv.second;
        if (std::sqrt(du * du + dv * dv) <= 0.25) ++close;
    }
    EXPECT_GE(double(close), 0.99 * double(pa.size())) << close << " of " << pa.size() << " within 0.25 px";

    // convert: the native set back.
    const test::RunResult c = test::run_lungtrack("convert --ct " + dcm + " --rtstruct " + rs + " --structure gtv --out " + d + "/converted");
    ASSERT_EQ(c.exit_status, 0) << c.output;
    const VolumeF ct_conv = read_ct_hu(d + "/converted/ct.mha");
    EXPECT_TRUE(ct_conv.grid.same_grid(ct_mha.grid, 1e-3));
    EXPECT_EQ(ct_conv.voxels, ct_dicom.voxels);
    EXPECT_EQ(read_label(d + "/converted/tumor.mha", ct_mha.grid).voxels, m_dicom.voxels);
}

}  // namespace
}  // namespace lt
