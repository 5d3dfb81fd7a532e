#include "app/plot/surface.h"

#include <cairo-pdf.h>

#include <algorithm>
#include <cmath>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace lt::plot {

void write_pdf(const std::string& path, const PdfInfo& info, int pages, const std::function<void(cairo_t*, int)>& draw) {
    write_atomically(path, [&](const std::string& tmp) {
        cairo_surface_t* s = cairo_pdf_surface_create(tmp.c_str(), kA4WidthPt, kA4HeightPt);
        cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_TITLE, info.title.c_str());
        cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_AUTHOR, info.author.c_str());
        cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_SUBJECT, info.subject.c_str());
        cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATOR, info.creator.c_str());
        cairo_t* cr = cairo_create(s);
        for (int p = 0; p < pages; ++p) {
            cairo_save(cr);
            draw(cr, p);
            cairo_restore(cr);
            cairo_show_page(cr);
        }
        const cairo_status_t st = cairo_status(cr);
        cairo_destroy(cr);
        cairo_surface_finish(s);
        const cairo_status_t fs = cairo_surface_status(s);
        cairo_surface_destroy(s);
        if (st != CAIRO_STATUS_SUCCESS || fs != CAIRO_STATUS_SUCCESS)
            throw InputError(path, std::string("PDF not written: ") + cairo_status_to_string(st != CAIRO_STATUS_SUCCESS ? st : fs));
    });
}

void write_png(const std::string& path, int w, int h, double scale, const std::function<void(cairo_t*)>& draw,
               const std::vector<std::pair<std::string, std::string>>& text) {
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_t* cr = cairo_create(s);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_scale(cr, scale, scale);
    draw(cr);
    cairo_destroy(cr);
    cairo_surface_flush(s);
    ui::RgbaImage img(w, h);
    const unsigned char* data = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const auto px = *reinterpret_cast<const std::uint32_t*>(data + std::size_t(y) * std::size_t(stride) + 4 * std::size_t(x));
            std::uint8_t* o = img.at(x, y);
            o[0] = std::uint8_t(px >> 16), o[1] = std::uint8_t(px >> 8), o[2] = std::uint8_t(px), o[3] = 255;
        }
    cairo_surface_destroy(s);
    ui::write_png_rgba8(path, img, text);
}

cairo_surface_t* grey_surface(const ImageF& img, RectI c, float lo, float hi) {
    const int w = std::max(1, c.w), h = std::max(1, c.h);
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
    cairo_surface_flush(s);
    unsigned char* data = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    const float scale = hi > lo ? 255.0f / (hi - lo) : 0.0f;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int sx = c.x + x, sy = c.y + y;
            float v = NAN;
            if (sx >= 0 && sy >= 0 && sx < img.width && sy < img.height) v = img.at(sx, sy);
            const std::uint32_t g = std::isfinite(v) ? std::uint32_t(std::clamp((v - lo) * scale, 0.0f, 255.0f)) : 0u;
            *reinterpret_cast<std::uint32_t*>(data + std::size_t(y) * std::size_t(stride) + 4 * std::size_t(x)) = g << 16 | g << 8 | g;
        }
    cairo_surface_mark_dirty(s);
    return s;
}

}  // namespace lt::plot
