// `lungtrack report --results DIR --geometry G --out OUT`: the QA report of a tracked series
// with the physicist's marks, headless. Composes the tracker's report module (app/report.h:
// per-projection composites, trajectory) with the workstation's data (marks, automatic
// misses) and adds the contact sheet of misses, a summary page and a CSV of the marks.
// Every file is written atomically; pixels carry no paths or names (those go into PNG text).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/annotations.h"
#include "app/args.h"
#include "app/commands.h"
#include "app/format.h"
#include "app/workstation_tracking.h"
#include "app/report.h"
#include "app/ui/font.h"
#include "app/ui/rgba_image.h"
#include "app/workstation_data.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/geometry_json.h"
#include "io/groundtruth.h"
#include "io/projection_io.h"

namespace lt {

namespace {

namespace fs = std::filesystem;

// FNV-1a 64 of a file's bytes: identifies the inputs in the report (not a security hash).
std::string file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return "absent";
    std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
        if (!in) break;
    }
    char out[32];
    std::snprintf(out, sizeof out, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
    return out;
}

std::string csv_quote(const std::string& s) {
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// A tile of the contact sheet: the projection around the matching window, both windows drawn.
ui::RgbaImage miss_tile(const ImageF& proj, const TrackRow& row, int tile_px, const std::string& caption,
                        ui::Color caption_color) {
    ui::RgbaImage tile(tile_px, tile_px + ui::kGlyphH, ui::Color{20, 20, 24, 255});
    float level = 0, window = 1;
    auto_window_level(proj, level, window);
    // Square crop centred on the matching window (or the whole detector when there is none).
    RectI c = row.first.empty() ? RectI{0, 0, proj.width, proj.height} : row.first;
    const int side = std::max({c.w, c.h, 16}) + 8;
    const int cx = c.x + c.w / 2, cy = c.y + c.h / 2;
    const double z = double(tile_px) / side;
    const int x0 = cx - side / 2, y0 = cy - side / 2;
    for (int y = 0; y < tile_px; ++y)
        for (int x = 0; x < tile_px; ++x) {
            const int sx = x0 + int(std::floor(x / z)), sy = y0 + int(std::floor(y / z));
            std::uint8_t g = 0;
            if (sx >= 0 && sy >= 0 && sx < proj.width && sy < proj.height) {
                const float t = (proj.at(sx, sy) - (level - 0.5f * window)) / window;
                g = std::uint8_t(std::lround(255.0 * std::clamp(std::isfinite(t) ? t : 0.f, 0.f, 1.f)));
            }
            std::uint8_t* p = tile.at(x, y + ui::kGlyphH);
            p[0] = p[1] = p[2] = g;
        }
    auto box = [&](const RectI& r, ui::Color col) {
        if (r.empty()) return;
        const int bx = int(std::floor((r.x - x0) * z)), by = int(std::floor((r.y - y0) * z)) + ui::kGlyphH;
        ui::stroke_rect(tile, ui::Rect{bx, by, int(r.w * z), int(r.h * z)}, col, 2);
    };
    box(row.first, ui::Color{0, 200, 255, 255});
    box(row.second, ui::Color{255, 210, 0, 255});
    ui::draw_text(tile, 2, 0, caption.substr(0, std::size_t(tile_px / ui::kGlyphW)), caption_color);
    return tile;
}

}  // namespace

int cmd_report(const CommandArgs& argv) {
    const Args a(argv, {"results", "out", "geometry", "groundtruth", "tolerance-mm", "max-images"});
    const std::string results = a.str("results"), out = a.str("out"), geometry_path = a.str("geometry");
    const double tolerance_mm = a.number_or("tolerance-mm", 2.0, 0.0, 1000.0);
    const int max_images = a.int_or("max-images", 200, 0, 100000);

    // Inputs first: nothing is written when one of them is wrong.
    const CbctGeometry geometry = read_geometry_json(geometry_path);
    const std::string csv_path = results + "/track.csv", ann_path = results + "/annotations.json";
    std::vector<TrackRow> rows = read_track_csv(csv_path);
    std::vector<GroundTruthRow> truth_rows;
    if (a.has("groundtruth")) truth_rows = read_groundtruth_csv(a.str("groundtruth"));
    const SeriesData data(geometry, rows, truth_rows, tolerance_mm);
    const Annotations marks = Annotations::load(ann_path, geometry.projections.size());
    nlohmann::json summary;
    if (fs::exists(results + "/summary.json")) {
        try {
            std::ifstream in(results + "/summary.json");
            summary = nlohmann::json::parse(in);
        } catch (const nlohmann::json::exception&) {
            throw InputError(results + "/summary.json", "not valid JSON");
        }
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (!fs::is_directory(out)) throw UsageError("cannot create report folder '" + out + "'");

    const std::vector<std::pair<std::string, std::string>> meta = {
        {"Software", std::string("lungtrack ") + LT_VERSION},
        {"lungtrack:track.csv", file_hash(csv_path)},
        {"lungtrack:geometry.json", file_hash(geometry_path)},
        {"lungtrack:annotations.json", file_hash(ann_path)},
        {"lungtrack:groundtruth.csv", a.has("groundtruth") ? file_hash(a.str("groundtruth")) : "none"}};

    // Per-projection composites of every marked or automatic miss, and the contact sheet.
    std::vector<TruthPoint> truth(data.size());
    for (std::size_t i = 0; i < data.size(); ++i)
        if (std::isfinite(data.truth_u(i))) truth[i] = TruthPoint{true, data.truth_u(i), data.truth_v(i)};
    std::vector<ui::RgbaImage> tiles;
    int written = 0;
    for (std::size_t i = 0; i < data.size(); ++i) {
        const TrackRow& r = data.rows()[i];
        const bool marked = marks.is_miss(r.index), automatic = data.automatic_miss(i);
        if (!marked && !automatic) continue;
        if (written >= max_images) break;
        const ImageF proj = load_projection(geometry, std::size_t(r.index));
        const double e = data.error_mm(i);
        std::string caption = "#" + std::to_string(r.index) + "  " + format_double("%.2f", r.angle_deg) + " deg  cc1 " +
                              format_double("%.3f", r.cc_first) + " cc2 " + format_double("%.3f", r.cc_second) + "  err " +
                              (std::isfinite(e) ? format_double("%.2f", e) + " mm" : std::string("-")) +
                              (marked ? "  MARKED MISS" : "") + (automatic ? "  AUTO MISS" : "");
        if (marked && !marks.note(r.index).empty()) caption += "  note: " + marks.note(r.index);
        char name[64];
        std::snprintf(name, sizeof name, "projection_%04d.png", r.index);
        write_projection_report_png((fs::path(out) / name).string(), proj, to_track_result(r), truth[i], caption);
        tiles.push_back(miss_tile(proj, r, 192, "#" + std::to_string(r.index) + (marked ? " M" : "") + (automatic ? " A" : ""),
                                  marked ? ui::Color{255, 90, 90, 255} : ui::Color{255, 170, 40, 255}));
        ++written;
    }
    if (!tiles.empty()) {
        const int cols = std::min<int>(8, int(tiles.size())), tile_w = tiles[0].width, tile_h = tiles[0].height;
        const int rows_n = (int(tiles.size()) + cols - 1) / cols, gap = 4, head = 24;
        ui::RgbaImage sheet(cols * (tile_w + gap) + gap, head + rows_n * (tile_h + gap) + gap, ui::Color{12, 12, 14, 255});
        ui::draw_text(sheet, gap, 4, "misses: M marked by the physicist, A automatic (error > " + format_double("%.1f", tolerance_mm) +
                                         " mm); cyan matching window, yellow tumour box",
                      ui::Color{230, 230, 230, 255});
        for (std::size_t k = 0; k < tiles.size(); ++k) {
            const int ox = gap + int(k % std::size_t(cols)) * (tile_w + gap), oy = head + int(k / std::size_t(cols)) * (tile_h + gap);
            for (int y = 0; y < tile_h; ++y)
                std::copy_n(tiles[k].at(0, y), std::size_t(tile_w) * 4, sheet.at(ox, oy + y));
        }
        ui::write_png_rgba8((fs::path(out) / "misses_contact_sheet.png").string(), sheet, meta);
    }

    std::vector<TrackResult> results_list;
    for (const TrackRow& r : data.rows()) results_list.push_back(to_track_result(r));
    write_trajectory_png((fs::path(out) / "trajectory.png").string(), results_list, data.have_truth() ? truth : std::vector<TruthPoint>{});

    // Summary page.
    const MissCounts c = data.counts(marks);
    std::vector<std::string> lines = {
        "lungtrack QA report",
        "",
        "projections: " + std::to_string(c.projections),
        "success rate (marked misses): " + format_double("%.1f", 100.0 * c.success_rate()) + "%  (" +
            std::to_string(c.projections - c.marked) + "/" + std::to_string(c.projections) + ")",
        "marked misses: " + std::to_string(c.marked),
    };
    if (c.have_truth) {
        lines.push_back("automatic misses (error > " + format_double("%.1f", tolerance_mm) + " mm): " + std::to_string(c.automatic) +
                        "  -> " + format_double("%.1f", 100.0 * c.automatic_success_rate()) + "%");
        lines.push_back("marked vs automatic disagree: " + std::to_string(c.disagree));
    } else {
        lines.push_back("no ground truth: automatic misses not scored");
    }
    if (summary.contains("timings_s") && summary["timings_s"].is_object()) {
        lines.push_back("");
        lines.push_back("tracking timings (s):");
        for (const auto& [k, v] : summary["timings_s"].items())
            if (v.is_number()) lines.push_back("  " + k + ": " + format_double("%.2f", v.get<double>()));
    }
    lines.push_back("");
    lines.push_back(std::string("software: lungtrack ") + LT_VERSION + "   (input hashes in this PNG's text chunks)");
    int page_w = 0;
    for (const auto& l : lines) page_w = std::max(page_w, ui::text_width_px(l, 1));
    ui::RgbaImage page(page_w + 48, int(lines.size()) * 20 + 48, ui::Color{20, 22, 26, 255});
    for (std::size_t k = 0; k < lines.size(); ++k)
        ui::draw_text(page, 24, 24 + int(k) * 20, lines[k], k == 0 ? ui::Color{90, 170, 255, 255} : ui::Color{230, 232, 235, 255});
    ui::write_png_rgba8((fs::path(out) / "summary.png").string(), page, meta);

    // The marks as CSV (index order), with the automatic verdict beside them.
    std::ostringstream m;
    m << "index,angle_deg,marked,automatic,error_mm,note\n";
    for (std::size_t i = 0; i < data.size(); ++i) {
        const TrackRow& r = data.rows()[i];
        const bool marked = marks.is_miss(r.index), automatic = data.automatic_miss(i);
        if (!marked && !automatic) continue;
        const double e = data.error_mm(i);
        m << r.index << ',' << format_double("%.4f", r.angle_deg) << ',' << int(marked) << ',' << int(automatic) << ','
          << (std::isnan(e) ? std::string("") : std::isinf(e) ? std::string("inf") : format_double("%.4f", e)) << ','
          << csv_quote(marks.note(r.index)) << '\n';
    }
    write_text_atomically((fs::path(out) / "marks.csv").string(), m.str());

    std::printf("report: %d projection images, %zu marked / %zu automatic misses, success %.1f%% -> %s\n", written, c.marked,
                c.automatic, 100.0 * c.success_rate(), out.c_str());
    return 0;
}

}  // namespace lt
