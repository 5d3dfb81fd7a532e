#include "io/varian_scan.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "io/ascii.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/varian_hnd.h"
#include "io/varian_xim.h"
#include "io/vendor_frames.h"
#include "io/xml.h"

namespace lt {

namespace fs = std::filesystem;

namespace {

// What the scan needs from one frame's header.
struct FrameInfo {
    int cols = 0, rows = 0;
    double angle_deg = 0.0;
    std::optional<double> pixel_u_mm, pixel_v_mm;
    std::optional<double> offset_x_mm, offset_y_mm;  // RTK's ProjectionOffsetX/Y
    double norm_chamber = 0.0;                       // 0: none
    double couch[3] = {0, 0, 0};                     // lat, lng, vrt (cm)
    bool empty = false;                              // a 0x0 .xim (no image)
};

FrameInfo frame_info(const std::string& path, bool xim) {
    FrameInfo f;
    if (!xim) {
        const HndFrame h = read_hnd(path, true);
        f.cols = h.cols;
        f.rows = h.rows;
        f.angle_deg = h.ct_projection_angle_deg;
        f.pixel_u_mm = h.pixel_x_mm;
        f.pixel_v_mm = h.pixel_y_mm;
        f.norm_chamber = h.norm_chamber;
        f.couch[0] = h.couch_lat_cm;
        f.couch[1] = h.couch_lng_cm;
        f.couch[2] = h.couch_vrt_cm;
        return f;
    }
    const XimFrame x = read_xim(path, true);
    f.cols = x.cols;
    f.rows = x.rows;
    f.empty = x.cols == 0;
    auto num = [&](const char* name) -> std::optional<double> {
        const auto v = x.number(name);
        if (v && !std::isfinite(*v)) throw InputError(path, std::string("property ") + name + " is not finite");
        return v;
    };
    if (const auto a = num("KVSourceRtn")) f.angle_deg = *a;
    else if (const auto g = num("GantryRtn")) f.angle_deg = *g + 90.0;
    else if (!f.empty) throw InputError(path, "has neither KVSourceRtn nor GantryRtn (the kV source angle)");
    if (const auto w = num("PixelWidth")) f.pixel_u_mm = *w * 10.0;
    if (const auto h = num("PixelHeight")) f.pixel_v_mm = *h * 10.0;
    if (const auto lat = num("KVDetectorLat")) f.offset_x_mm = *lat * 10.0;
    if (const auto lng = num("KVDetectorLng")) f.offset_y_mm = *lng * 10.0;
    if (const auto n = num("KVNormChamber")) f.norm_chamber = *n;
    const char* couch[3] = {"CouchLat", "CouchLng", "CouchVrt"};
    for (int k = 0; k < 3; ++k)
        if (const auto c = num(couch[k])) f.couch[k] = *c;
    return f;
}

// Angular distance in degrees, modulo 360 (air frames are matched by direction, not by value).
double angle_distance(double a, double b) {
    double d = std::fmod(std::fabs(a - b), 360.0);
    return d > 180.0 ? 360.0 - d : d;
}

}  // namespace

bool is_varian_scan_folder(const std::string& dir) {
    std::error_code ec;
    return fs::is_directory(dir, ec) && fs::is_regular_file(fs::path(dir) / "Scan.xml", ec);
}

CbctGeometry read_varian_scan(const std::string& dir) {
    const std::string xml_path = (fs::path(dir) / "Scan.xml").string();
    const XmlElement root = read_xml_file(xml_path);
    if (root.local_name() != "Scan") throw InputError(xml_path, "root element <" + excerpt(root.name) + ">, expected <Scan>");
    const XmlElement* acq = root.child("Acquisitions");
    if (!acq) throw InputError(xml_path, "no <Acquisitions> element");
    auto opt = [&](const char* tag) -> std::optional<double> {
        const XmlElement* e = acq->child(tag);
        if (!e) return std::nullopt;
        return xml_number(*e, xml_path);
    };
    auto need = [&](const char* tag) {
        const auto v = opt(tag);
        if (!v) throw InputError(xml_path, std::string("<Acquisitions> has no <") + tag + ">");
        return *v;
    };
    auto text = [&](const char* tag) -> std::string {
        const XmlElement* e = acq->child(tag);
        return e ? xml_trimmed_text(*e) : std::string();
    };

    const std::vector<std::string> xims = list_files_with_extension(dir, ".xim", true, "Calibrations");
    const std::vector<std::string> hnds = list_files_with_extension(dir, ".hnd", true, "Calibrations");
    if (!xims.empty() && !hnds.empty()) throw InputError(dir, "holds both .xim and .hnd frames: one scan has one kind");
    if (xims.empty() && hnds.empty()) throw InputError(dir, "a scan folder with Scan.xml but no .xim or .hnd frames");
    const bool xim = !xims.empty();
    const std::vector<std::string>& frames = xim ? xims : hnds;

    CbctGeometry g;
    g.base_dir = dir;
    g.values = ProjectionValues::LineIntegral;
    double scan_offset_x = 0.0, scan_offset_y = 0.0;
    if (acq->child("CalibratedSAD")) {  // OBI
        g.sad_mm = need("CalibratedSAD");
        g.sid_mm = need("CalibratedSID");
        scan_offset_x = need("CalibratedDetectorOffsetX");
        scan_offset_y = need("CalibratedDetectorOffsetY");
        const std::string fan = text("FanType");
        if (fan.empty()) throw InputError(xml_path, "<Acquisitions> has no <FanType>");
        if (ascii_lower(fan) == "halffan") scan_offset_x += need("DetectorPosLat");
        else if (ascii_lower(fan) != "fullfan") throw InputError(xml_path, "<FanType> '" + excerpt(fan) + "' (expected HalfFan or FullFan)");
    } else {  // TrueBeam
        g.sad_mm = need("SAD");
        g.sid_mm = need("SID");
        scan_offset_x = opt("ImagerLat").value_or(0.0);
    }
    if (!(g.sad_mm > 0.0) || !(g.sid_mm > g.sad_mm))
        throw InputError(xml_path, "SAD " + std::to_string(g.sad_mm) + " mm and SID " + std::to_string(g.sid_mm) +
                                       " mm: need 0 < SAD < SID");
    const double frame_rate = opt("FrameRate").value_or(0.0);

    // Air frames: Calibrations/Air-*/**/ of the frames' kind; the bowtie's when the scan used one.
    std::vector<std::pair<std::string, FrameInfo>> airs;
    {
        std::error_code ec;
        std::vector<std::string> cands;
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            if (!it->is_directory(ec) || ascii_lower(it->path().filename().string()) != "calibrations") continue;
            for (fs::directory_iterator a(it->path(), ec); !ec && a != end; a.increment(ec))
                if (a->is_directory(ec) && ascii_lower(a->path().filename().string()).rfind("air", 0) == 0)
                    for (const std::string& f : list_files_with_extension(a->path().string(), xim ? ".xim" : ".hnd", true))
                        cands.push_back(f);
        }
        const std::string bowtie = ascii_lower(text("Bowtie"));
        const bool with_bowtie = !bowtie.empty() && bowtie != "none";
        std::vector<std::string> named;
        for (const std::string& c : cands) {
            const std::string n = ascii_lower(fs::path(c).filename().string());
            const bool is_bowtie = n.rfind("filterbowtie", 0) == 0, is_filter = n.rfind("filter", 0) == 0;
            if (with_bowtie ? is_bowtie : (is_filter && !is_bowtie)) named.push_back(c);
        }
        if (named.empty()) named = cands;
        for (const std::string& c : named) {
            FrameInfo fi = frame_info(c, xim);
            if (!fi.empty) airs.emplace_back(c, fi);
        }
        std::sort(airs.begin(), airs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    }
    if (xim && airs.empty())
        throw InputError(dir, "no air frame (Calibrations/Air-*/Filter*.xim): .xim frames cannot be normalised");

    double couch_lo[3] = {1e300, 1e300, 1e300}, couch_hi[3] = {-1e300, -1e300, -1e300};
    const char* couch_names[3] = {"CouchLat", "CouchLng", "CouchVrt"};
    std::optional<FrameInfo> first;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const FrameInfo f = frame_info(frames[i], xim);
        if (f.empty) continue;  // TrueBeam writes 0x0 frames for beam-off moments
        if (!first) {
            first = f;
            g.detector.cols = f.cols;
            g.detector.rows = f.rows;
            const auto pu = f.pixel_u_mm ? f.pixel_u_mm : opt("ImagerResX");
            const auto pv = f.pixel_v_mm ? f.pixel_v_mm : opt("ImagerResY");
            if (!pu || !pv) throw InputError(frames[i], "no pixel size (PixelWidth/PixelHeight, or ImagerResX/Y in Scan.xml)");
            g.detector.pixel_u_mm = *pu;
            g.detector.pixel_v_mm = *pv;
            if (!(*pu > 0.0 && *pv > 0.0)) throw InputError(frames[i], "pixel size is not positive");
            const auto sx = opt("ImagerSizeX"), sy = opt("ImagerSizeY");
            if ((sx && *sx != f.cols) || (sy && *sy != f.rows))
                throw InputError(frames[i], "is " + std::to_string(f.cols) + "x" + std::to_string(f.rows) +
                                                ", Scan.xml's ImagerSizeX/Y says " + std::to_string(int(sx.value_or(f.cols))) +
                                                "x" + std::to_string(int(sy.value_or(f.rows))));
        } else {
            if (f.cols != first->cols || f.rows != first->rows)
                throw InputError(frames[i], "is " + std::to_string(f.cols) + "x" + std::to_string(f.rows) + ", the first frame is " +
                                                std::to_string(first->cols) + "x" + std::to_string(first->rows));
            if ((f.pixel_u_mm && std::fabs(*f.pixel_u_mm - g.detector.pixel_u_mm) > 1e-9) ||
                (f.pixel_v_mm && std::fabs(*f.pixel_v_mm - g.detector.pixel_v_mm) > 1e-9))
                throw InputError(frames[i], "pixel size differs from the first frame's");
        }
        for (int k = 0; k < 3; ++k) {
            couch_lo[k] = std::min(couch_lo[k], f.couch[k]);
            couch_hi[k] = std::max(couch_hi[k], f.couch[k]);
            if (couch_hi[k] - couch_lo[k] > 0.1)
                throw InputError(frames[i], std::string("the couch moves during the scan (") + couch_names[k] + " from " +
                                                std::to_string(couch_lo[k]) + " to " + std::to_string(couch_hi[k]) +
                                                " cm): one isocentre cannot represent it");
        }
        ProjectionEntry e;
        e.file = fs::relative(frames[i], dir).string();
        e.angle_deg = f.angle_deg;
        e.time_s = frame_rate > 0.0 ? double(g.projections.size()) / frame_rate : 0.0;
        const double ox = f.offset_x_mm.value_or(scan_offset_x), oy = f.offset_y_mm.value_or(scan_offset_y);
        e.offset_mm = glm::dvec2(ox, -oy);
        e.format = xim ? ProjectionFormat::VarianXim : ProjectionFormat::VarianHnd;
        e.flip_rows = true;
        if (airs.empty()) {
            e.air_counts = kHndDefaultAirCounts;
        } else {
            const auto* best = &airs[0];
            for (const auto& a : airs)
                if (angle_distance(a.second.angle_deg, f.angle_deg) < angle_distance(best->second.angle_deg, f.angle_deg))
                    best = &a;
            if (best->second.cols != f.cols || best->second.rows != f.rows)
                throw InputError(best->first, "air frame is " + std::to_string(best->second.cols) + "x" +
                                                  std::to_string(best->second.rows) + ", the frames are " +
                                                  std::to_string(f.cols) + "x" + std::to_string(f.rows));
            e.air_file = fs::relative(best->first, dir).string();
            if (f.norm_chamber > 0.0 && best->second.norm_chamber > 0.0) e.air_scale = f.norm_chamber / best->second.norm_chamber;
        }
        g.projections.push_back(e);
    }
    if (g.projections.empty()) throw InputError(dir, "no frame holds an image");
    return g;
}

}  // namespace lt
