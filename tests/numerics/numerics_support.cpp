#include "numerics/numerics_support.h"

#include <cmath>
#include <memory>
#include <random>

#include "renderer/gl_context.h"

namespace lt::numerics {

double ncc_double(const ImageF& target, const ImageF& templ, int x0, int y0) {
    const int w = templ.width, h = templ.height;
    double mt = 0.0, mw = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) mt += templ.at(x, y), mw += target.at(x0 + x, y0 + y);
    const double n = double(w) * double(h);
    mt /= n, mw /= n;
    double stw = 0.0, stt = 0.0, sww = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double a = double(templ.at(x, y)) - mt, b = double(target.at(x0 + x, y0 + y)) - mw;
            stw += a * b, stt += a * a, sww += b * b;
        }
    if (stt == 0.0 || sww == 0.0) return NAN;
    return stw / std::sqrt(stt * sww);
}

ImageF textured(int w, int h, double offset, double amplitude, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    ImageF img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y) = float(offset + amplitude * (std::sin(0.37 * x + 0.2 * seed) * std::cos(0.23 * y) +
                                                       0.4 * std::sin(0.011 * x * y + seed) + 0.3 * noise(rng)));
    return img;
}

ImageF crop(const ImageF& img, int x0, int y0, int w, int h) {
    ImageF out(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) out.at(x, y) = img.at(x0 + x, y0 + y);
    return out;
}

GlContext& gl() {
    static std::unique_ptr<GlContext> ctx = GlContext::create_headless();
    ctx->make_current();
    return *ctx;
}

}  // namespace lt::numerics
