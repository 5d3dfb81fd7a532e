// The vendor binary formats and the XML reader, on fixtures built byte by byte from the
// published layouts (tests/io/vendor_writers.h), with refusals of bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/errors.h"
#include "io/elekta_xvi.h"
#include "io/varian_hnd.h"
#include "io/varian_xim.h"
#include "io/vendor_frames.h"
#include "io/xml.h"
#include "io/vendor_writers.h"
#include "support/test_support.h"

namespace lt {
namespace {

using test::Bytes;

// ---- XML -------------------------------------------------------------------------------

TEST(Xml, ElementsAttributesEntitiesCdataAndComments) {
    const XmlElement r = parse_xml(
        "\xEF\xBB\xBF<?xml version=\"1.0\"?>\n<!DOCTYPE RTKGEOMETRY>\n<!-- c -->\n"
        "<a:Root x='1' y=\"&lt;&amp;&#65;&#x42;\">\n  <SAD> 100.5 </SAD><!-- skip -->\n"
        "  <T><![CDATA[<raw> & ]]>&gt;</T><E/>\n</a:Root>\n",
        "t.xml");
    EXPECT_EQ(r.name, "a:Root");
    EXPECT_EQ(r.local_name(), "Root");
    ASSERT_NE(r.attribute("y"), nullptr);
    EXPECT_EQ(*r.attribute("y"), "<&AB");
    EXPECT_EQ(*r.attribute("x"), "1");
    ASSERT_NE(r.child("SAD"), nullptr);
    EXPECT_EQ(xml_number(*r.child("SAD"), "t.xml"), 100.5);
    EXPECT_EQ(r.child("T")->text, "<raw> & >");
    EXPECT_NE(r.child("E"), nullptr);
    EXPECT_EQ(r.child("E")->line, 6);
    EXPECT_EQ(r.child("Nope"), nullptr);
}

TEST(Xml, MalformedDocumentsAreRefusedWithTheLine) {
    const char* bad[] = {
        "<a><b></a></b>",          // mismatched
        "<a>",                     // unclosed
        "<a x='1' x='2'/>",        // duplicate attribute
        "<a>&nbsp;</a>",           // unknown entity
        "<a>&#0;</a>",             // bad character reference
        "<a/><b/>",                // two roots
        "<a/>text",                // text after the root
        "<!DOCTYPE a [<!ENTITY e 'x'>]><a/>",  // internal subset
        "<a><!-- -- --></a>",      // '--' in a comment
        "<a x=1/>",                // unquoted attribute
        "<a x='<'/>",              // '<' in an attribute
        "",                        // no root
        "<a><![CDATA[x</a>",       // unterminated CDATA
        "<a>& b</a>",              // stray '&'
    };
    for (const char* s : bad) {
        const std::string msg = test::input_error([&] { parse_xml(s, "bad.xml"); });
        EXPECT_NE(msg.find("bad.xml: malformed XML at line"), std::string::npos) << s << " -> '" << msg << "'";
    }
    std::string deep;
    for (int i = 0; i < 300; ++i) deep += "<a>";
    EXPECT_NE(test::input_error([&] { parse_xml(deep, "deep.xml"); }).find("deeper than 256"), std::string::npos);
    const XmlElement n = parse_xml("<a><x>1e999</x><y>2.5mm</y><z>maybe</z></a>", "n.xml");
    EXPECT_NE(test::input_error([&] { xml_number(*n.child("x"), "n.xml"); }).find("not a finite number"), std::string::npos);
    EXPECT_NE(test::input_error([&] { xml_number(*n.child("y"), "n.xml"); }).find("not a finite number"), std::string::npos);
    EXPECT_NE(test::input_error([&] { xml_bool(*n.child("z"), "n.xml"); }).find("not true or false"), std::string::npos);
}

// ---- Elekta .his ---------------------------------------------------------------------------

TEST(ElektaHis, HandBuiltHeaderAndPixels) {
    const std::string d = test::scratch_dir("vendor_his");
    // 3 columns x 2 rows, one frame, 4 bytes of extra header, written field by field.
    Bytes b;
    b.u16(0x7000).u16(68).u16(100).u32(68 + 4 + 12).u16(4);  // type, header size, version, file size, extra
    b.u16(0).u16(0).u16(1).u16(2);                             // ULX ULY BRX BRY: cols = 3, rows = 2
    b.u16(1).u16(0).f64(0.0).u16(4);                           // frames, correction, time, type 4
    b.zeros(68 - b.b.size());
    b.u8(0xEE).u8(0xEE).u8(0xEE).u8(0xEE);                     // extra header, skipped
    for (unsigned v : {0u, 1u, 32768u, 65534u, 65535u, 1000u}) b.u16(v);
    b.save(d + "/a.his");
    const HisFile h = read_his(d + "/a.his");
    EXPECT_EQ(h.cols, 3);
    EXPECT_EQ(h.rows, 2);
    EXPECT_EQ(h.frames, 1);
    ASSERT_EQ(h.pixels.size(), 6u);
    EXPECT_EQ(h.pixels[2], 32768);
    EXPECT_EQ(h.pixels[5], 1000);
    // ln(65536 / (65536 - s)); 0 and 65535 read as 1.
    EXPECT_NEAR(xvi_line_integral(32768), std::log(2.0), 1e-12);
    EXPECT_NEAR(xvi_line_integral(65534), std::log(65536.0 / 2.0), 1e-12);
    EXPECT_NEAR(xvi_line_integral(0), std::log(65536.0 / 65535.0), 1e-12);
    EXPECT_NEAR(xvi_line_integral(65535), std::log(65536.0 / 65535.0), 1e-12);
}

TEST(ElektaHis, BadFilesAreRefused) {
    const std::string d = test::scratch_dir("vendor_his_bad");
    const Bytes good = test::his_file(4, 3, {std::vector<std::uint16_t>(12, 7)});
    auto expect = [&](const Bytes& b, const std::string& what) {
        test::expect_refused(b, d + "/x.his", [](const std::string& p) { read_his(p); }, what);
    };
    Bytes magic = good;
    magic.b[1] = 0x71;
    expect(magic, "not a Heimann HIS file");
    Bytes trunc = good;
    trunc.b.resize(trunc.b.size() - 1);
    expect(trunc, "does not match its header");
    Bytes longer = good;
    longer.zeros(2);
    expect(longer, "does not match its header");
    Bytes type = good;
    type.b[32] = 8;
    expect(type, "type of numbers 8");
    Bytes corners = good;
    corners.b[16] = 0;  // BRX < ULX after making ULX 1
    corners.b[12] = 1;
    expect(corners, "absurd");
    Bytes tiny;
    tiny.u16(0x7000);
    expect(tiny, "shorter than the 68-byte HIS header");
    EXPECT_NE(test::input_error([&] { read_his(d + "/missing.his"); }).find("cannot open"), std::string::npos);
    good.save(d + "/g.his");
    EXPECT_NE(test::input_error([&] { read_his(d + "/g.his", 1); }).find("frame 1 does not exist"), std::string::npos);
}

// ---- Varian predictive code, .hnd and .xim ----------------------------------------------------

// 4x3 pixels; the first 5 raw, then differences of 1, 2, 4, 4, 1, 4, 4 bytes (worked by hand:
// pixel k is predicted as p[k-1] + p[k-4] - p[k-5]).
const std::vector<std::uint32_t> kHandPixels = {100, 101, 103, 106, 105, 108, 1000, 40000, 200, 300, 1000000, 301};
Bytes hand_table() { return Bytes().u8(0xA4).u8(0x28); }  // codes 0,1,2,2 | 0,2,2
Bytes hand_stream() {
    Bytes s;
    for (std::uint32_t v : {100u, 101u, 103u, 106u, 105u}) s.u32(v);
    s.i8(2).i16(890).i32(38997).i32(-39799).i8(97).i32(998808).i32(-1038699);
    return s;
}

TEST(VarianHnd, HandBuiltCompressedStream) {
    const std::string d = test::scratch_dir("vendor_hnd");
    Bytes h;
    h.text("VARIAN hand-built", 32).zeros(1024 - 32);
    h.put_u32(120, 4);
    h.put_u32(124, 3);
    h.put_f64(352, 0.784);
    h.put_f64(360, 0.784);
    h.put_f64(432, -123.5);  // dCTProjectionAngle
    h.put_f64(440, 42.0);    // dCTNormChamber
    h.put_f64(288, -14.5);   // dIDUPosLat
    h.append(hand_table()).append(hand_stream());
    h.save(d + "/a.hnd");
    const HndFrame f = read_hnd(d + "/a.hnd");
    EXPECT_EQ(f.cols, 4);
    EXPECT_EQ(f.rows, 3);
    EXPECT_EQ(f.pixels, kHandPixels);
    EXPECT_EQ(f.ct_projection_angle_deg, -123.5);
    EXPECT_EQ(f.norm_chamber, 42.0);
    EXPECT_EQ(f.idu_pos_lat_cm, -14.5);
    EXPECT_EQ(f.pixel_x_mm, 0.784);

    // The stream cut short, a code 3, a short header, a zero pixel size, trailing junk.
    auto expect = [&](const Bytes& b, const std::string& what) {
        test::expect_refused(b, d + "/x.hnd", [](const std::string& p) { read_hnd(p); }, what);
    };
    Bytes cut = h;
    cut.b.resize(cut.b.size() - 3);
    expect(cut, "runs past its end");
    Bytes code3 = h;
    code3.b[1024] = 0xA7;
    expect(code3, "invalid difference code 3");
    Bytes shorth = h;
    shorth.b.resize(1000);
    expect(shorth, "shorter than the 1024-byte HND header");
    Bytes pix = h;
    pix.put_f64(352, 0.0);
    expect(pix, "pixel size");
    Bytes size = h;
    size.put_u32(120, 100000);
    expect(size, "absurd");
    Bytes junk = h;
    junk.zeros(40);
    expect(junk, "does not match its header");
    // An absurd (but in-range) size on a small file is refused before any pixel is allocated.
    Bytes huge = h;
    huge.put_u32(120, 16384);
    huge.put_u32(124, 16);
    huge.zeros(70000);  // enough for the code table (61440 bytes), far too little for the stream
    expect(huge, "runs past its end");
    // A generated 128x128 round trip through the test writer.
    std::vector<std::uint32_t> px(128 * 128);
    for (std::size_t k = 0; k < px.size(); ++k) px[k] = std::uint32_t((k * 2654435761u) % 200000u);
    test::hnd_file(128, 128, px, {}).save(d + "/big.hnd");
    EXPECT_EQ(read_hnd(d + "/big.hnd").pixels, px);
}

Bytes hand_xim(bool compressed) {
    Bytes x;
    x.raw("VMS.XI").u8(0).u8(0).i32(1).i32(4).i32(3).i32(32).i32(4).i32(compressed ? 1 : 0);
    if (compressed) {
        const Bytes t = hand_table(), s = hand_stream();
        x.i32(2).append(t).i32(std::int32_t(s.b.size())).append(s).i32(48);
    } else {
        x.i32(48);
        for (std::uint32_t v : kHandPixels) x.u32(v);
    }
    x.i32(3).i32(1).i32(2).i32(3);  // histogram of 3 bins
    x.i32(4);                       // properties
    x.i32(11).raw("KVSourceRtn").i32(1).f64(-95.25);
    x.i32(10).raw("PixelWidth").i32(1).f64(0.0388);
    x.i32(4).raw("Note").i32(2).i32(5).raw("hello");
    x.i32(3).raw("Arr").i32(4).i32(16).f64(1.5).f64(2.5);
    return x;
}

TEST(VarianXim, HandBuiltCompressedAndUncompressed) {
    const std::string d = test::scratch_dir("vendor_xim");
    for (bool compressed : {true, false}) {
        hand_xim(compressed).save(d + "/a.xim");
        const XimFrame f = read_xim(d + "/a.xim");
        EXPECT_EQ(f.cols, 4);
        EXPECT_EQ(f.rows, 3);
        EXPECT_EQ(f.compressed, compressed);
        EXPECT_EQ(f.pixels, kHandPixels);
        ASSERT_TRUE(f.number("KVSourceRtn").has_value());
        EXPECT_EQ(*f.number("KVSourceRtn"), -95.25);
        EXPECT_EQ(*f.number("PixelWidth"), 0.0388);
        EXPECT_EQ(f.properties.at("Note").text, "hello");
        EXPECT_EQ(f.properties.at("Arr").numbers, (std::vector<double>{1.5, 2.5}));
        EXPECT_FALSE(f.number("Arr").has_value());
    }
    // The header alone (a scan's listing) skips the pixels but reads the same properties.
    for (bool compressed : {true, false}) {
        hand_xim(compressed).save(d + "/h.xim");
        const XimFrame f = read_xim(d + "/h.xim", true);
        EXPECT_TRUE(f.pixels.empty());
        EXPECT_EQ(f.cols, 4);
        EXPECT_EQ(*f.number("KVSourceRtn"), -95.25);
        EXPECT_EQ(f.properties.at("Arr").numbers, (std::vector<double>{1.5, 2.5}));
        Bytes cut = hand_xim(compressed);
        cut.b.resize(cut.b.size() - 5);
        test::expect_refused(cut, d + "/hc.xim", [](const std::string& p) { read_xim(p, true); }, "truncated");
        Bytes size = hand_xim(compressed);
        size.put_u32(compressed ? 32 + 4 + 2 + 4 + 40 : 32, 44);  // the uncompressed / buffer size field
        test::expect_refused(size, d + "/hs.xim", [](const std::string& p) { read_xim(p, true); }, "does not match");
    }
    // 16-bit uncompressed through the test writer.
    test::xim_file(3, 2, {0, 1, 65535, 32768, 7, 9}, false, {}, 2).save(d + "/u16.xim");
    EXPECT_EQ(read_xim(d + "/u16.xim").pixels, (std::vector<std::uint32_t>{0, 1, 65535, 32768, 7, 9}));
}

TEST(VarianXim, BadFilesAreRefused) {
    const std::string d = test::scratch_dir("vendor_xim_bad");
    auto expect = [&](const Bytes& b, const std::string& what) {
        test::expect_refused(b, d + "/x.xim", [](const std::string& p) { read_xim(p); }, what);
    };
    const Bytes c = hand_xim(true), u = hand_xim(false);
    Bytes magic = c;
    magic.b[0] = 'W';
    expect(magic, "not a Varian XIM file");
    // The compressed buffer says it is shorter than the pixels need: the stream runs past its end.
    Bytes short_stream = c;
    short_stream.put_u32(8 + 24 + 4 + 2, 20);
    expect(short_stream, "runs past its end");
    Bytes size = u;
    size.put_u32(32, 44);  // uncompressed buffer size != 4*3*4
    expect(size, "does not match");
    Bytes trunc = c;
    trunc.b.resize(trunc.b.size() - 5);
    expect(trunc, "truncated");
    Bytes bpp = c;
    bpp.put_u32(24, 3);
    expect(bpp, "bytes per pixel 3");
    Bytes dims = c;
    dims.put_u32(12, 0x7FFFFFFF);
    expect(dims, "absurd");
    Bytes tail = c;
    tail.u8(1);
    expect(tail, "after the last property");
    Bytes huge = c;
    huge.put_u32(12, 16384);
    huge.put_u32(16, 16384);
    expect(huge, "covers fewer than");
    Bytes code3 = c;
    code3.b[8 + 24 + 4] = 0xFF;
    expect(code3, "invalid difference code 3");
}

}  // namespace
}  // namespace lt
