#include "app/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/ui/rgba_image.h"
#include "core/errors.h"

namespace lt {
namespace {

using ui::Color;
using ui::RgbaImage;

constexpr Color kCyan{0, 220, 255, 255}, kYellow{255, 220, 0, 255}, kRed{255, 40, 40, 255}, kGreen{40, 230, 60, 255},
    kWhite{255, 255, 255, 255}, kGrey{120, 120, 120, 255}, kDark{20, 20, 24, 255};

void put(RgbaImage& img, int x, int y, Color c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    std::uint8_t* p = img.at(x, y);
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
    p[3] = 255;
}

void line(RgbaImage& img, double x0, double y0, double x1, double y1, Color c) {
    const int n = int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n;
        put(img, int(std::lround(x0 + t * (x1 - x0))), int(std::lround(y0 + t * (y1 - y0))), c);
    }
}

void cross(RgbaImage& img, double x, double y, int arm, Color c) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    line(img, x - arm, y, x + arm, y, c);
    line(img, x, y - arm, x, y + arm, c);
}

void rect(RgbaImage& img, const RectI& r, Color c) {
    if (!r.empty()) ui::stroke_rect(img, ui::Rect{r.x, r.y, r.w, r.h}, c, 1);
}

}  // namespace

void write_projection_report_png(const std::string& path, const ImageF& projection, const TrackResult& r,
                                 const TruthPoint& truth, const std::string& caption) {
    if (projection.empty()) throw UsageError("report: empty projection");
    std::vector<float> finite;
    finite.reserve(projection.px.size());
    for (float v : projection.px)
        if (std::isfinite(v)) finite.push_back(v);
    float lo = 0.0f, hi = 1.0f;
    if (!finite.empty()) {
        std::sort(finite.begin(), finite.end());
        lo = finite[finite.size() / 100];
        hi = finite[finite.size() - 1 - finite.size() / 100];
    }
    const float scale = hi > lo ? 255.0f / (hi - lo) : 0.0f;
    const int zoom = std::max(1, 512 / std::max(projection.width, projection.height));  // small detectors drawn larger
    const int top = 20;  // caption strip
    RgbaImage img(std::max(projection.width * zoom, 420), projection.height * zoom + top, kDark);
    for (int y = 0; y < projection.height * zoom; ++y)
        for (int x = 0; x < projection.width * zoom; ++x) {
            const float v = projection.at(x / zoom, y / zoom);
            const std::uint8_t g = std::isfinite(v) ? std::uint8_t(std::clamp((v - lo) * scale, 0.0f, 255.0f)) : 0;
            put(img, x, y + top, Color{g, g, g, 255});
        }
    // Detector pixel centres are integers: pixel p covers [p - 0.5, p + 0.5), drawn at zoom·p.
    auto to_img = [&](double p) { return (p + 0.5) * zoom - 0.5; };
    auto shifted = [&](RectI q) { return RectI{q.x * zoom, q.y * zoom + top, q.w * zoom, q.h * zoom}; };
    rect(img, shifted(r.first), kCyan);
    rect(img, shifted(r.second), kYellow);
    if (truth.known) cross(img, to_img(truth.u_px), to_img(truth.v_px) + top, 6, kGreen);
    cross(img, to_img(r.u_px), to_img(r.v_px) + top, 6, kRed);
    ui::draw_text(img, 4, 2, caption, kWhite);
    ui::write_png_rgba8(path, img, {{"Software", "lungtrack track"}});
}

void write_trajectory_png(const std::string& path, const std::vector<TrackResult>& results,
                          const std::vector<TruthPoint>& truth) {
    if (results.empty()) throw UsageError("report: no results to plot");
    const int W = 900, panel_h = 260, margin_l = 60, margin_r = 16, top = 24, gap = 36;
    RgbaImage img(W, top + 2 * panel_h + gap + 24, kDark);
    double a0 = results.front().angle_deg, a1 = a0;
    for (const TrackResult& r : results) {
        a0 = std::min(a0, r.angle_deg);
        a1 = std::max(a1, r.angle_deg);
    }
    if (!(a1 > a0)) a1 = a0 + 1.0;
    ui::draw_text(img, 4, 4, "tumour centroid vs gantry angle: truth (green line), tracked (red dots)", kWhite);
    for (int panel = 0; panel < 2; ++panel) {
        auto value = [&](double u, double v) { return panel == 0 ? u : v; };
        double lo = INFINITY, hi = -INFINITY;
        for (std::size_t i = 0; i < results.size(); ++i) {
            const double t = value(results[i].u_px, results[i].v_px);
            if (std::isfinite(t)) lo = std::min(lo, t), hi = std::max(hi, t);
            if (i < truth.size() && truth[i].known) {
                const double g = value(truth[i].u_px, truth[i].v_px);
                lo = std::min(lo, g);
                hi = std::max(hi, g);
            }
        }
        if (!(hi >= lo)) lo = 0.0, hi = 1.0;
        const double pad = std::max(1.0, 0.08 * (hi - lo));
        lo -= pad;
        hi += pad;
        const int y0 = top + panel * (panel_h + gap), x0 = margin_l, pw = W - margin_l - margin_r;
        ui::stroke_rect(img, ui::Rect{x0, y0, pw, panel_h}, kGrey, 1);
        auto px = [&](double angle) { return x0 + (angle - a0) / (a1 - a0) * (pw - 1); };
        auto py = [&](double val) { return y0 + panel_h - 1 - (val - lo) / (hi - lo) * (panel_h - 1); };
        char label[64];
        std::snprintf(label, sizeof label, "%s_px", panel == 0 ? "u" : "v");
        ui::draw_text(img, 4, y0 + panel_h / 2 - 8, label, kWhite);
        std::snprintf(label, sizeof label, "%.0f", hi);
        ui::draw_text(img, 4, y0, label, kGrey);
        std::snprintf(label, sizeof label, "%.0f", lo);
        ui::draw_text(img, 4, y0 + panel_h - 16, label, kGrey);
        bool have_prev = false;
        double prev_x = 0, prev_y = 0;
        for (std::size_t i = 0; i < results.size() && i < truth.size(); ++i) {
            if (!truth[i].known) {
                have_prev = false;
                continue;
            }
            const double x = px(results[i].angle_deg), y = py(value(truth[i].u_px, truth[i].v_px));
            if (have_prev) line(img, prev_x, prev_y, x, y, kGreen);
            prev_x = x;
            prev_y = y;
            have_prev = true;
        }
        for (const TrackResult& r : results) {
            const double t = value(r.u_px, r.v_px);
            const double x = px(r.angle_deg);
            if (!std::isfinite(t)) {
                line(img, x, y0 + panel_h - 1, x, y0 + panel_h - 6, kGrey);
                continue;
            }
            const double y = py(t);
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) put(img, int(std::lround(x)) + dx, int(std::lround(y)) + dy, kRed);
        }
    }
    char axis[96];
    std::snprintf(axis, sizeof axis, "angle_deg %.1f .. %.1f", a0, a1);
    ui::draw_text(img, margin_l, top + 2 * panel_h + gap + 4, axis, kWhite);
    ui::write_png_rgba8(path, img, {{"Software", "lungtrack track"}});
}

}  // namespace lt
