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

}  // namespace lt
