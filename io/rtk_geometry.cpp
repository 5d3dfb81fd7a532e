#include "io/rtk_geometry.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/printable.h"
#include "io/ascii.h"
#include "io/elekta_xvi.h"
#include "io/metaimage.h"
#include "io/varian_hnd.h"
#include "io/varian_scan.h"
#include "io/varian_xim.h"
#include "io/vendor_frames.h"
#include "io/xml.h"

namespace lt {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kRoot = "RTKThreeDCircularGeometry";

// The nine parameters of one projection.
struct Params {
    std::map<std::string, double> v{{"SourceToIsocenterDistance", 0.0}, {"SourceToDetectorDistance", 0.0},
                                    {"GantryAngle", 0.0},               {"ProjectionOffsetX", 0.0},
                                    {"ProjectionOffsetY", 0.0},         {"OutOfPlaneAngle", 0.0},
                                    {"InPlaneAngle", 0.0},              {"SourceOffsetX", 0.0},
                                    {"SourceOffsetY", 0.0},             {"RadiusCylindricalDetector", 0.0}};
    bool has_sid = false, has_sdd = false, has_angle = false;
};

bool is_collimation(std::string_view n) { return n.rfind("Collimation", 0) == 0; }

void read_param(const XmlElement& e, const std::string& path, Params& p) {
    const std::string n(e.local_name());
    const double x = xml_number(e, path);
    if (n == "Angle" || n == "GantryAngle") {  // "Angle": RTK's older spelling
        p.v["GantryAngle"] = x;
        p.has_angle = true;
        return;
    }
    const auto it = p.v.find(n);
    if (it == p.v.end()) throw InputError(path, "unknown element <" + n + "> at line " + std::to_string(e.line));
    it->second = x;
    if (n == "SourceToIsocenterDistance") p.has_sid = true;
    if (n == "SourceToDetectorDistance") p.has_sdd = true;
}

// What an RTK projection image tells of the detector. RTK's vendor readers centre their images.
struct ImageInfo {
    int cols = 0, rows = 0, slices = 1;
    double pixel_u_mm = 1.0, pixel_v_mm = 1.0;
    glm::dvec2 centre_shift{0.0};  // where the image centre is in RTK detector coordinates (u, v)
    ProjectionFormat format = ProjectionFormat::Image;
};

ImageInfo rtk_image_info(const std::string& file) {
    ImageInfo info;
    const std::string ext = ascii_lower(fs::path(file).extension().string());
    if (ext == ".his") {
        const HisFile h = read_his(file, -1);
        info.cols = h.cols;
        info.rows = h.rows;
        info.slices = h.frames;
        info.pixel_u_mm = kXviPanelMm / h.cols;  // as RTK's rtkHisImageIO
        info.pixel_v_mm = kXviPanelMm / h.rows;
        info.format = ProjectionFormat::ElektaHis;
        return info;
    }
    if (ext == ".hnd") {
        const HndFrame h = read_hnd(file, true);
        info.cols = h.cols;
        info.rows = h.rows;
        info.pixel_u_mm = h.pixel_x_mm;
        info.pixel_v_mm = h.pixel_y_mm;
        info.format = ProjectionFormat::VarianHnd;
        return info;
    }
    if (ext == ".xim") {
        const XimFrame x = read_xim(file, true);
        const auto pw = x.number("PixelWidth"), ph = x.number("PixelHeight");
        if (x.cols == 0 || !pw || !ph || !(*pw > 0.0) || !(*ph > 0.0))
            throw InputError(file, "an .xim projection needs an image and positive PixelWidth/PixelHeight");
        info.cols = x.cols;
        info.rows = x.rows;
        info.pixel_u_mm = *pw * 10.0;  // cm
        info.pixel_v_mm = *ph * 10.0;
        info.format = ProjectionFormat::VarianXim;
        return info;
    }
    const MetaImage h = read_metaimage_header(file);
    const GridGeometry& gr = h.grid;
    if (std::fabs(gr.direction[0][0] - 1.0) > 1e-6 || std::fabs(gr.direction[1][1] - 1.0) > 1e-6)
        throw InputError(file, "projection image direction is not the identity (rotated or flipped detector axes)");
    info.cols = gr.size[0];
    info.rows = gr.size[1];
    info.slices = h.ndims == 3 ? gr.size[2] : 1;
    info.pixel_u_mm = gr.spacing_mm.x;
    info.pixel_v_mm = gr.spacing_mm.y;
    info.centre_shift = glm::dvec2(gr.origin_mm.x + 0.5 * (gr.size[0] - 1) * gr.spacing_mm.x,
                                   gr.origin_mm.y + 0.5 * (gr.size[1] - 1) * gr.spacing_mm.y);
    return info;
}

std::string num(double x) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, x);
    return std::string(buf, r.ptr);
}

}  // namespace

std::array<double, 12> rtk_projection_matrix(double sad_mm, double sdd_mm, double gantry_deg, double ox, double oy) {
    const double a = gantry_deg * kPi / 180.0, c = std::cos(a), s = std::sin(a);
    const double r0[4] = {-sdd_mm * c, 0.0, sdd_mm * s, 0.0};
    const double r1[4] = {0.0, -sdd_mm, 0.0, 0.0};
    const double r2[4] = {s, 0.0, c, -sad_mm};
    std::array<double, 12> m{};
    for (int k = 0; k < 4; ++k) {
        m[std::size_t(k)] = r0[k] - ox * r2[k];
        m[std::size_t(4 + k)] = r1[k] - oy * r2[k];
        m[std::size_t(8 + k)] = r2[k];
    }
    return m;
}

bool is_rtk_geometry_file(const std::string& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    if (ascii_lower(fs::path(path).extension().string()) != ".xml") return false;
    std::ifstream f(path);
    std::string head(4096, '\0');
    f.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(f.gcount()));
    return head.find(std::string("<") + kRoot) != std::string::npos;
}

std::vector<std::string> rtk_projection_files_beside(const std::string& xml_path) {
    const std::string dir = fs::path(xml_path).parent_path().empty() ? "." : fs::path(xml_path).parent_path().string();
    std::vector<std::string> files = list_files_with_extension(dir, ".mha", false);
    const std::vector<std::string> mhd = list_files_with_extension(dir, ".mhd", false);
    files.insert(files.end(), mhd.begin(), mhd.end());
    std::sort(files.begin(), files.end());
    // No MetaImage: the vendor frames RTK reads directly (one kind; mixed kinds are refused later).
    for (const char* ext : {".his", ".hnd", ".xim"})
        if (files.empty()) files = list_files_with_extension(dir, ext, false);
    return files;
}

CbctGeometry read_rtk_geometry(const std::string& path, const std::vector<std::string>& projection_files) {
    const XmlElement root = read_xml_file(path);
    if (root.local_name() != kRoot) throw InputError(path, "root element <" + excerpt(root.name) + ">, expected <" + kRoot + ">");
    if (const std::string* v = root.attribute("version"); v && *v != "2" && *v != "3")
        throw InputError(path, "RTK geometry version " + *v + " (2 and 3 are read)");
    Params global;
    std::vector<Params> per;
    std::vector<std::optional<std::array<double, 12>>> matrices;
    for (const XmlElement& e : root.children) {
        if (e.local_name() == "Projection") continue;
        if (is_collimation(e.local_name())) continue;
        read_param(e, path, global);
    }
    for (const XmlElement& pe : root.children) {
        if (pe.local_name() != "Projection") continue;
        Params p = global;
        p.has_angle = false;
        std::optional<std::array<double, 12>> m;
        for (const XmlElement& e : pe.children) {
            if (e.local_name() == "Matrix") {
                std::istringstream in(e.text);
                std::array<double, 12> mm{};
                for (double& x : mm)
                    if (!(in >> x) || !std::isfinite(x))
                        throw InputError(path, "<Matrix> at line " + std::to_string(e.line) + " is not 12 finite numbers");
                std::string extra;
                if (in >> extra) throw InputError(path, "<Matrix> at line " + std::to_string(e.line) + " has more than 12 numbers");
                m = mm;
            } else if (!is_collimation(e.local_name())) {
                read_param(e, path, p);
            }
        }
        if (!p.has_angle) throw InputError(path, "<Projection> at line " + std::to_string(pe.line) + " has no <GantryAngle>");
        per.push_back(p);
        matrices.push_back(m);
    }
    if (per.empty()) throw InputError(path, "no <Projection>");
    if (!global.has_sid && !per[0].has_sid) throw InputError(path, "no <SourceToIsocenterDistance>");
    if (!global.has_sdd && !per[0].has_sdd) throw InputError(path, "no <SourceToDetectorDistance>");

    CbctGeometry g;
    g.sad_mm = per[0].v["SourceToIsocenterDistance"];
    g.sid_mm = per[0].v["SourceToDetectorDistance"];
    if (g.sid_mm == 0.0) throw InputError(path, "SourceToDetectorDistance 0 (a parallel beam) cannot be represented");
    if (!(g.sad_mm > 0.0) || !(g.sid_mm > g.sad_mm))
        throw InputError(path, "SourceToIsocenterDistance " + num(g.sad_mm) + " and SourceToDetectorDistance " +
                                   num(g.sid_mm) + ": need 0 < SAD < SID");

    // Detector and the slices of the listed images.
    if (projection_files.empty()) throw InputError(path, "no projection images to go with the geometry");
    struct Slice {
        std::string file;
        int index = -1;
        ProjectionFormat format = ProjectionFormat::Image;
    };
    std::vector<Slice> slices;
    ImageInfo first;
    for (std::size_t f = 0; f < projection_files.size(); ++f) {
        const ImageInfo info = rtk_image_info(projection_files[f]);
        if (f == 0) {
            first = info;
            g.detector.cols = info.cols;
            g.detector.rows = info.rows;
            g.detector.pixel_u_mm = info.pixel_u_mm;
            g.detector.pixel_v_mm = info.pixel_v_mm;
        } else if (info.cols != first.cols || info.rows != first.rows || info.format != first.format ||
                   std::fabs(info.pixel_u_mm - first.pixel_u_mm) > 1e-9 ||
                   std::fabs(info.pixel_v_mm - first.pixel_v_mm) > 1e-9 ||
                   glm::length(info.centre_shift - first.centre_shift) > 1e-6) {
            throw InputError(projection_files[f], "detector (kind, size, spacing or origin) differs from " + projection_files[0]);
        }
        if (info.slices > 1)
            for (int k = 0; k < info.slices; ++k) slices.push_back({projection_files[f], k, info.format});
        else
            slices.push_back({projection_files[f], -1, info.format});
    }
    const glm::dvec2 centre_shift = first.centre_shift;
    if (slices.size() != per.size())
        throw InputError(path, "has " + std::to_string(per.size()) + " projections, the images hold " +
                                   std::to_string(slices.size()));
    const fs::path base = fs::path(path).parent_path();
    g.base_dir = base.empty() ? "." : base.string();
    g.values = ProjectionValues::LineIntegral;

    for (std::size_t i = 0; i < per.size(); ++i) {
        Params& p = per[i];
        const std::string where = "projection " + std::to_string(i) + ": ";
        for (const char* n : {"OutOfPlaneAngle", "InPlaneAngle", "SourceOffsetX", "SourceOffsetY", "RadiusCylindricalDetector"})
            if (p.v[n] != 0.0)
                throw InputError(path, where + n + " " + num(p.v[n]) + " cannot be represented (our geometry has none)");
        if (p.v["SourceToIsocenterDistance"] != g.sad_mm || p.v["SourceToDetectorDistance"] != g.sid_mm)
            throw InputError(path, where + "SourceToIsocenterDistance/SourceToDetectorDistance differ from the first "
                                           "projection's: one SAD and SID per scan");
        const double ox = p.v["ProjectionOffsetX"], oy = p.v["ProjectionOffsetY"], a = p.v["GantryAngle"];
        if (matrices[i]) {
            const auto mine = rtk_projection_matrix(g.sad_mm, g.sid_mm, a, ox, oy);
            double scale = 0.0, err = 0.0;
            for (std::size_t k = 0; k < 12; ++k) {
                scale = std::max(scale, std::fabs(mine[k]));
                err = std::max(err, std::fabs(mine[k] - (*matrices[i])[k]));
            }
            if (!(err <= 1e-6 * scale)) throw InputError(path, where + "<Matrix> does not match the parameters");
        }
        ProjectionEntry e;
        e.file = fs::relative(slices[i].file, g.base_dir).string();
        e.index_in_file = slices[i].index;
        e.format = slices[i].format;
        if (e.format == ProjectionFormat::VarianHnd || e.format == ProjectionFormat::VarianXim)
            e.air_counts = kHndDefaultAirCounts;  // RTK's I0 for Varian raw frames
        e.angle_deg = a;
        e.offset_mm = glm::dvec2(ox + centre_shift.x, -(oy + centre_shift.y));
        e.flip_rows = true;
        g.projections.push_back(e);
    }
    return g;
}

void write_rtk_geometry(const std::string& path, const CbctGeometry& g) {
    if (g.projections.empty()) throw std::invalid_argument(path + ": write_rtk_geometry of a geometry without projections");
    if (g.isocenter_mm != glm::dvec3(0.0))
        throw std::invalid_argument(path + ": isocenter_mm is not (0, 0, 0): RTK's geometry puts the isocentre at the origin");
    auto finite = [&](double x) {
        if (!std::isfinite(x)) throw std::invalid_argument(path + ": non-finite number in the geometry");
        return num(x);
    };
    std::ostringstream out;
    out << "<?xml version=\"1.0\"?>\n<!DOCTYPE RTKGEOMETRY>\n<" << kRoot << " version=\"3\">\n";
    out << "  <SourceToIsocenterDistance>" << finite(g.sad_mm) << "</SourceToIsocenterDistance>\n";
    out << "  <SourceToDetectorDistance>" << finite(g.sid_mm) << "</SourceToDetectorDistance>\n";
    for (const ProjectionEntry& e : g.projections) {
        const double ox = e.offset_mm.x, oy = -e.offset_mm.y;
        out << "  <Projection>\n    <GantryAngle>" << finite(e.angle_deg) << "</GantryAngle>\n";
        if (ox != 0.0) out << "    <ProjectionOffsetX>" << finite(ox) << "</ProjectionOffsetX>\n";
        if (oy != 0.0) out << "    <ProjectionOffsetY>" << finite(oy) << "</ProjectionOffsetY>\n";
        const auto m = rtk_projection_matrix(g.sad_mm, g.sid_mm, e.angle_deg, ox, oy);
        out << "    <Matrix>\n";
        for (int r = 0; r < 3; ++r) {
            out << "     ";
            for (int c = 0; c < 4; ++c) out << ' ' << num(m[std::size_t(4 * r + c)]);
            out << '\n';
        }
        out << "    </Matrix>\n  </Projection>\n";
    }
    out << "</" << kRoot << ">\n";
    const std::string text = out.str();
    write_text_atomically(path, text);
}

}  // namespace lt
