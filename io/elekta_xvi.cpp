#include "io/elekta_xvi.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/printable.h"
#include "io/byte_reader.h"
#include "io/vendor_frames.h"
#include "io/xml.h"

namespace lt {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kHisHeaderBytes = 68;

}  // namespace

HisFile read_his(const std::string& path, int frame, std::size_t memory_cap_bytes) {
    // Read the header alone first, so a huge file is refused by its header before we read it.
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw InputError(path, "cannot open file (missing or not a regular file)");
    const std::uintmax_t file_size = fs::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read its size");
    const std::vector<std::uint8_t> bytes = read_file_range(path, 0, kHisHeaderBytes);
    ByteReader r(bytes, path);
    if (bytes.size() < kHisHeaderBytes)
        r.fail("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the 68-byte HIS header");
    const std::uint16_t type = r.u16("file type");
    const std::uint16_t header = r.u16("header size");
    if (type != 0x7000) r.fail("not a Heimann HIS file (file type 0x" + [&] {
                                   char b[8];
                                   std::snprintf(b, sizeof b, "%04x", type);
                                   return std::string(b);
                               }() + ", expected 0x7000)");
    if (header != kHisHeaderBytes) r.fail("HIS header size " + std::to_string(header) + " (expected 68)");
    r.u16("header version");
    r.u32("file size");
    const std::uint16_t extra = r.u16("image header size");
    const int ulx = r.u16("ULX"), uly = r.u16("ULY"), brx = r.u16("BRX"), bry = r.u16("BRY");
    const int frames = r.u16("number of frames");
    r.u16("correction");
    r.f64("integration time");
    const std::uint16_t numbers = r.u16("type of numbers");
    if (brx < ulx || bry < uly || bry - uly + 1 > 16384 || brx - ulx + 1 > 16384)
        r.fail("image corners (" + std::to_string(ulx) + "," + std::to_string(uly) + ")-(" + std::to_string(brx) + "," +
               std::to_string(bry) + ") are absurd");
    if (numbers != 4) r.fail("type of numbers " + std::to_string(numbers) + " (only 4, 16-bit unsigned, is supported)");
    if (frames < 1) r.fail("holds no frame");
    HisFile h;
    h.cols = bry - uly + 1;
    h.rows = brx - ulx + 1;
    h.frames = frames;
    h.data_offset = kHisHeaderBytes + extra;
    const std::size_t frame_bytes = std::size_t(h.cols) * std::size_t(h.rows) * 2;
    const std::size_t expected = h.data_offset + frame_bytes * std::size_t(frames);
    if (file_size != expected)
        r.fail("file of " + std::to_string(file_size) + " bytes does not match its header (" + std::to_string(h.cols) + "x" +
               std::to_string(h.rows) + " pixels x " + std::to_string(frames) + " frames after " +
               std::to_string(h.data_offset) + " header bytes = " + std::to_string(expected) + ")");
    if (frame < 0) return h;
    if (frame >= frames)
        r.fail("frame " + std::to_string(frame) + " does not exist (the file holds " + std::to_string(frames) + ")");
    if (frame_bytes / 2 * 4 > memory_cap_bytes) r.fail("frame of " + std::to_string(h.cols) + "x" + std::to_string(h.rows) + " is over the memory cap");
    const std::vector<std::uint8_t> px = read_file_range(path, h.data_offset + frame_bytes * std::size_t(frame), frame_bytes);
    if (px.size() != frame_bytes) r.fail("truncated: frame " + std::to_string(frame) + " is cut short");
    const std::uint8_t* p = px.data();
    h.pixels.resize(std::size_t(h.cols) * std::size_t(h.rows));
    for (std::size_t k = 0; k < h.pixels.size(); ++k) h.pixels[k] = std::uint16_t(p[2 * k] | (p[2 * k + 1] << 8));
    return h;
}

bool is_xvi_scan_folder(const std::string& dir) {
    std::error_code ec;
    return fs::is_directory(dir, ec) && fs::is_regular_file(fs::path(dir) / "_Frames.xml", ec);
}

CbctGeometry read_xvi_scan(const std::string& dir) {
    const std::string xml_path = (fs::path(dir) / "_Frames.xml").string();
    const XmlElement root = read_xml_file(xml_path);
    if (root.local_name() != "ProjectionImages")
        throw InputError(xml_path, "root element <" + excerpt(root.name) + ">, expected <ProjectionImages>");
    const XmlElement* frames_el = root.child("Frames");
    if (!frames_el) throw InputError(xml_path, "no <Frames> element");
    const auto frame_els = frames_el->children_named("Frame");
    if (frame_els.empty()) throw InputError(xml_path, "<Frames> holds no <Frame>");

    const std::vector<std::string> his = list_files_with_extension(dir, ".his", false);
    if (his.empty()) throw InputError(dir, "an XVI scan folder without .his frames");
    // Map each <Frame> to (file, frame in file): one frame per file, or one file holding all.
    std::vector<std::pair<std::string, int>> where;
    HisFile first = read_his(his[0], -1);
    if (his.size() == 1 && first.frames > 1) {
        for (int k = 0; k < first.frames; ++k) where.emplace_back(his[0], k);
    } else {
        for (const std::string& f : his) {
            const HisFile h = read_his(f, -1);
            if (h.frames != 1) throw InputError(f, "holds " + std::to_string(h.frames) + " frames; a scan of several .his files needs one frame each");
            if (h.cols != first.cols || h.rows != first.rows)
                throw InputError(f, "is " + std::to_string(h.cols) + "x" + std::to_string(h.rows) + ", " + his[0] + " is " +
                                        std::to_string(first.cols) + "x" + std::to_string(first.rows));
            where.emplace_back(f, -1);
        }
    }
    if (where.size() != frame_els.size())
        throw InputError(xml_path, "lists " + std::to_string(frame_els.size()) + " frames, the folder holds " +
                                       std::to_string(where.size()) + " .his frames");

    CbctGeometry g;
    g.sad_mm = kXviSadMm;
    g.sid_mm = kXviSidMm;
    g.detector.cols = first.cols;
    g.detector.rows = first.rows;
    g.detector.pixel_u_mm = kXviPanelMm / first.cols;
    g.detector.pixel_v_mm = kXviPanelMm / first.rows;
    g.values = ProjectionValues::LineIntegral;
    g.base_dir = dir;
    for (std::size_t i = 0; i < frame_els.size(); ++i) {
        const XmlElement& fe = *frame_els[i];
        auto need = [&](const char* tag) -> const XmlElement& {
            const XmlElement* c = fe.child(tag);
            if (!c) throw InputError(xml_path, "<Frame> at line " + std::to_string(fe.line) + " has no <" + tag + ">");
            return *c;
        };
        const XmlElement* exposed = fe.child("Exposed");
        const XmlElement* inactive = fe.child("Inactive");
        if (exposed && !xml_bool(*exposed, xml_path)) continue;
        if (inactive && xml_bool(*inactive, xml_path)) continue;
        ProjectionEntry e;
        e.file = fs::relative(where[i].first, dir).string();
        e.index_in_file = where[i].second;
        e.angle_deg = xml_number(need("GantryAngle"), xml_path);
        const double uc = xml_number(need("UCentre"), xml_path), vc = xml_number(need("VCentre"), xml_path);
        e.offset_mm = glm::dvec2(-uc, vc);
        if (const XmlElement* t = fe.child("DeltaMS")) e.time_s = xml_number(*t, xml_path) / 1000.0;
        e.format = ProjectionFormat::ElektaHis;
        e.flip_rows = true;
        g.projections.push_back(e);
    }
    if (g.projections.empty()) throw InputError(xml_path, "no frame is exposed and active");
    return g;
}

}  // namespace lt
