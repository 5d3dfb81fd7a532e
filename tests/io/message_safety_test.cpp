// No message echoes a control byte (#17 item 3): each reader's error path that quotes bytes of
// the file it read, fed an escape sequence and a long run of bytes, gives one line with the
// bytes escaped (\x1b) and cut (excerpt: 60 bytes a quote), never the raw bytes.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "app/annotations.h"
#include "app/track_csv.h"
#include "io/dicom_ct.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/metaimage.h"
#include "io/projection_io.h"
#include "io/rtstruct.h"
#include "io/varian_xim.h"
#include "io/vendor_writers.h"
#include "io/xml.h"
#include "support/dicom_fixture.h"
#include "support/test_support.h"

namespace lt {
namespace {

// An escape sequence (clear screen, set the terminal's title, bell) and 4000 more bytes.
const std::string kEvil = std::string("\x1b[2J\x1b]0;owned\x07") + std::string(4000, 'A');

// The same bytes as a JSON string's content (JSON must escape control characters itself).
const std::string kEvilJson = std::string("\\u001b[2J\\u001b]0;owned\\u0007") + std::string(4000, 'A');

bool has_control_byte(const std::string& s) {
    for (unsigned char c : s)
        if (c < 0x20 || c == 0x7F) return true;
    return false;
}

// `read` must throw an InputError whose message shows the quoted bytes escaped, in one short line.
template <class Read>
void expect_safe(Read&& read, const std::string& what, std::size_t max_bytes = 600) {
    const std::string msg = test::input_error(read);
    ASSERT_FALSE(msg.empty()) << what << ": no InputError";
    EXPECT_FALSE(has_control_byte(msg)) << what << ": " << msg;
    EXPECT_NE(msg.find("\\x1b[2J"), std::string::npos) << what << ": the quote is not in the message: " << msg;
    EXPECT_LT(msg.size(), max_bytes) << what << ": not cut: " << msg.size() << " bytes";
}

TEST(MessageSafety, TextReadersEscapeAndCutWhatTheyQuote) {
    const std::string dir = test::scratch_dir("message_safety_text");
    const std::string mha = dir + "/ct.mha";
    test::save_text(mha, "ObjectType = Image\nNDims = 3\n" + kEvil + " = 1\nElementDataFile = LOCAL\n");
    expect_safe([&] { read_metaimage(mha); }, "MetaImage header key");

    const std::string gj = dir + "/geometry.json";
    test::save_text(gj, "{\"" + kEvilJson + "\": 1}");
    expect_safe([&] { read_geometry_json(gj); }, "geometry.json key");

    const std::string gt = dir + "/groundtruth.csv";
    test::save_text(gt, "index,angle_deg,u_px,v_px\n0,90," + kEvil + ",1\n");
    expect_safe([&] { read_groundtruth_csv(gt); }, "groundtruth.csv number");

    const std::string tc = dir + "/track.csv";
    test::save_text(tc, std::string(test::kTrackCsvHeader) + "0," + kEvil + ",1,2,0.9,0.9,ok,0,0,1,1,0,0,1,1\n");
    expect_safe([&] { read_track_csv(tc); }, "track.csv number");

    const std::string an = dir + "/annotations.json";
    test::save_text(an, "{\"format\": \"lungtrack-annotations\", \"version\": 1, \"" + kEvilJson + "\": 0, \"misses\": []}");
    expect_safe([&] { Annotations::load(an, 10); }, "annotations key");

    const std::string xml = dir + "/scan.xml";  // _Frames.xml, Scan.xml and RTK's XML share it
    test::save_text(xml, "<?xml version=\"1.0\"?>\n<a><n>" + kEvil + "</n></a>\n");
    expect_safe([&] { xml_number(read_xml_file(xml).children.at(0), xml); }, "XML number");

    // A file name is shown whole (it names the file to open), escaped: a short one here.
    CbctGeometry g = test::stack_geometry(4, 4, 1, "p.exr");
    g.projections[0].file = "p." + kEvil.substr(0, 40);
    g.projections[0].index_in_file = -1;
    const std::string gj2 = dir + "/g2.json";
    write_geometry_json(gj2, g);
    expect_safe([&] { load_projection(read_geometry_json(gj2), 0); }, "projection file type", 1000);
}

TEST(MessageSafety, BinaryAndDicomReadersEscapeAndCutWhatTheyQuote) {
    const std::string dir = test::scratch_dir("message_safety_binary");
    // .xim: a property whose name (up to 256 bytes) carries the bytes and whose string length is
    // negative.
    test::Bytes x = test::xim_file(2, 2, {1, 2, 3, 4}, false, {});
    x.b.resize(x.b.size() - 4);  // the property count, written again with one evil property
    const std::string name = kEvil.substr(0, 200);
    x.i32(1).i32(std::int32_t(name.size())).raw(name).i32(2).i32(-5);
    const std::string xim = dir + "/p.xim";
    x.save(xim);
    expect_safe([&] { read_xim(xim); }, ".xim property name");

    // DICOM CT: two series, descriptions in the list that asks to choose one.
    const std::string ct = dir + "/ct";
    std::filesystem::create_directories(ct);
    for (int s = 0; s < 2; ++s)
        for (int k = 0; k < 2; ++k) {
            test::dcm::CtSlice sl;
            sl.series_uid = "1.2.826.0.1.3680043.9.7777.1" + std::to_string(s);
            sl.sop_instance_uid = "1.2.826.0.1.3680043.9.7777.3." + std::to_string(10 * s + k);
            sl.description = kEvil;
            sl.position = glm::dvec3(0.0, 0.0, 2.0 * k);
            sl.pixels.assign(std::size_t(sl.rows * sl.cols), 0);
            test::dcm::write_bytes(ct + "/IM" + std::to_string(10 * s + k),
                                   test::dcm::part10(test::dcm::ct_slice_dataset(sl)));
        }
    expect_safe([&] { read_dicom_ct(ct); }, "DICOM series description");

    // RTSTRUCT: the structure names listed when the asked one is missing.
    test::dcm::Structure st;
    st.name = kEvil;
    test::dcm::Contour c;
    c.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    st.contours.push_back(c);
    const std::string rs = dir + "/rs.dcm";
    test::dcm::write_bytes(rs, test::dcm::part10(test::dcm::rtstruct_dataset({st})));
    GridGeometry grid;
    grid.size = {4, 4, 2};
    expect_safe([&] { read_rtstruct_mask(rs, "GTV", grid, "1.2.826.0.1.3680043.9.7777.2"); }, "RTSTRUCT names");
}

}  // namespace
}  // namespace lt
