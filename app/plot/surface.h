// Where the charts land: a multi-page PDF (written atomically) or a PNG (through
// ui::write_png_rgba8, so it carries the same tEXt chunks as the other report images).
#pragma once
#include <cairo.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "app/ui/rgba_image.h"
#include "core/image.h"

namespace lt::plot {

inline constexpr double kA4WidthPt = 595.276, kA4HeightPt = 841.890;

struct PdfInfo {
    std::string title, author, subject, creator;
};
// draw(cr, page) is called once per page (0 .. pages−1) on an A4 portrait page in points.
void write_pdf(const std::string& path, const PdfInfo& info, int pages, const std::function<void(cairo_t*, int)>& draw);

// draw(cr) on a white w x h pixel canvas, 1 user unit = `scale` pixels.
void write_png(const std::string& path, int w_px, int h_px, double scale, const std::function<void(cairo_t*)>& draw,
               const std::vector<std::pair<std::string, std::string>>& text = {});

// A grey image of `img` windowed to [lo, hi] (cairo RGB24; NaN black). Caller destroys it.
cairo_surface_t* grey_surface(const ImageF& img, RectI crop, float lo, float hi);

}  // namespace lt::plot
