#include "tracking/ncc.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/parallel.h"
#include "tracking/sat.h"

namespace lt {
namespace {

// Windows whose SAT variance is below this fraction of the whole crop's energy lose more than
// ~8 of double's 16 digits in the difference: recompute them directly.
constexpr double kSatCancellationRatio = 1e-8;


bool is_flat(double sum_sq_dev, double n, double mean) {
    return !(sum_sq_dev > 0.0) || std::sqrt(sum_sq_dev / n) <= kNccFlatRelative * std::abs(mean);
}

// Numerator sum fz(s,t)·ws(x+s, y+t) for every position of a P = pw x ph map.
void numerator_direct(const std::vector<double>& ws, int cw, const std::vector<double>& fz, int tw, int th, int pw,
                      int ph, std::vector<double>& num) {
    parallel_for(ph, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < pw; ++x) {
                double s = 0.0;
                for (int t = 0; t < th; ++t) {
                    const double* w = &ws[std::size_t(y + t) * std::size_t(cw) + std::size_t(x)];
                    const double* f = &fz[std::size_t(t) * std::size_t(tw)];
                    for (int u = 0; u < tw; ++u) s += f[u] * w[u];
                }
                num[std::size_t(y) * std::size_t(pw) + std::size_t(x)] = s;
            }
    }, 4);
}

void numerator_fourier(const std::vector<double>& ws, int cw, int ch, const std::vector<double>& fz, int tw, int th,
                       int pw, int ph, std::vector<double>& num) {
    const int M = cv::getOptimalDFTSize(ch), N = cv::getOptimalDFTSize(cw);
    cv::Mat a = cv::Mat::zeros(M, N, CV_64F), b = cv::Mat::zeros(M, N, CV_64F);
    cv::Mat(ch, cw, CV_64F, const_cast<double*>(ws.data())).copyTo(a(cv::Rect(0, 0, cw, ch)));
    cv::Mat(th, tw, CV_64F, const_cast<double*>(fz.data())).copyTo(b(cv::Rect(0, 0, tw, th)));
    cv::dft(a, a, 0, ch);
    cv::dft(b, b, 0, th);
    cv::Mat c;
    cv::mulSpectrums(a, b, c, 0, /*conjB=*/true);  // correlation, not convolution
    cv::dft(c, c, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT, ph);
    for (int y = 0; y < ph; ++y)
        for (int x = 0; x < pw; ++x) num[std::size_t(y) * std::size_t(pw) + std::size_t(x)] = c.at<double>(y, x);
}

}  // namespace

NccMap ncc_map(const ImageF& target, const ImageF& templ, const RectI& candidates, NccMethod method) {
    NccMap m;
    if (target.empty() || templ.empty() || templ.width > target.width || templ.height > target.height) return m;
    const int tw = templ.width, th = templ.height;
    const RectI all{0, 0, target.width - tw + 1, target.height - th + 1};
    const RectI cand = candidates.empty() ? all : candidates.intersect(all);
    if (cand.empty()) return m;
    const int pw = cand.w, ph = cand.h, cw = pw + tw - 1, ch = ph + th - 1;
    const double n = double(tw) * double(th);

    // Crop, shifted by its own mean (in double) so sums stay small and exact.
    std::vector<double> ws(std::size_t(cw) * std::size_t(ch));
    double mean = 0.0;
    for (int y = 0; y < ch; ++y)
        for (int x = 0; x < cw; ++x) {
            const double v = target.at(cand.x + x, cand.y + y);
            ws[std::size_t(y) * std::size_t(cw) + std::size_t(x)] = v;
            mean += v;
        }
    mean /= double(ws.size());
    for (double& v : ws) v -= mean;
    const SummedAreaTable sat(ws.data(), cw, ch, 0.0);
    const double total_sq = sat.total_sq();

    std::vector<double> fz(templ.px.begin(), templ.px.end());
    double fmean = 0.0;
    for (double v : fz) fmean += v;
    fmean /= n;
    double a2 = 0.0;
    for (double& v : fz) {
        v -= fmean;
        a2 += v * v;
    }

    m.width = pw;
    m.height = ph;
    m.origin_x = cand.x;
    m.origin_y = cand.y;
    m.flat_template = is_flat(a2, n, fmean);
    m.cc.assign(std::size_t(pw) * std::size_t(ph), 0.0);
    m.flat.assign(m.cc.size(), 0);

    std::vector<double> num(m.cc.size(), 0.0);
    if (!m.flat_template) {
        if (method == NccMethod::OpenCv) {
            cv::Mat wf, ff, r;
            cv::Mat(ch, cw, CV_64F, ws.data()).convertTo(wf, CV_32F);
            cv::Mat(th, tw, CV_64F, fz.data()).convertTo(ff, CV_32F);
            cv::matchTemplate(wf, ff, r, cv::TM_CCOEFF_NORMED);
            for (int y = 0; y < ph; ++y)
                for (int x = 0; x < pw; ++x) num[std::size_t(y) * std::size_t(pw) + std::size_t(x)] = r.at<float>(y, x);
        } else {
            const double direct_cost = n * double(pw) * double(ph);
            const double mn = double(cv::getOptimalDFTSize(ch)) * double(cv::getOptimalDFTSize(cw));
            const double fourier_cost = 12.0 * mn * std::log2(std::max(2.0, mn));
            const bool direct = method == NccMethod::Direct || (method == NccMethod::Auto && direct_cost <= fourier_cost);
            if (direct)
                numerator_direct(ws, cw, fz, tw, th, pw, ph, num);
            else
                numerator_fourier(ws, cw, ch, fz, tw, th, pw, ph, num);
        }
    }

    // Denominators from the SAT; exactness guard; flat windows; the CC itself.
    std::vector<int> flat_rows(std::size_t(ph), 0);
    const double sqrt_a2 = std::sqrt(a2);
    parallel_for(ph, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < pw; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(pw) + std::size_t(x);
                const double s1 = sat.sum(x, y, tw, th), s2 = sat.sum_sq(x, y, tw, th);
                double var_n = s2 - s1 * s1 / n;
                double local_mean = s1 / n;
                double numer = num[i];
                if (!(var_n > kSatCancellationRatio * total_sq)) {
                    // Two-pass direct sums: exact where the SAT difference is not.
                    double lm = 0.0;
                    for (int t = 0; t < th; ++t)
                        for (int u = 0; u < tw; ++u) lm += ws[std::size_t(y + t) * std::size_t(cw) + std::size_t(x + u)];
                    lm /= n;
                    double v2 = 0.0, nm = 0.0;
                    for (int t = 0; t < th; ++t)
                        for (int u = 0; u < tw; ++u) {
                            const double d = ws[std::size_t(y + t) * std::size_t(cw) + std::size_t(x + u)] - lm;
                            v2 += d * d;
                            nm += d * fz[std::size_t(t) * std::size_t(tw) + std::size_t(u)];
                        }
                    var_n = v2;
                    local_mean = lm;
                    if (method != NccMethod::OpenCv) numer = nm;  // OpenCV's own value stays its own
                }
                if (is_flat(var_n, n, mean + local_mean)) {
                    m.flat[i] = 1;
                    ++flat_rows[std::size_t(y)];
                    continue;
                }
                if (m.flat_template) continue;
                const double cc = method == NccMethod::OpenCv ? numer : numer / (sqrt_a2 * std::sqrt(var_n));
                m.cc[i] = std::clamp(cc, -1.0, 1.0);
            }
    }, 8);
    for (int c : flat_rows) m.flat_windows += c;
    return m;
}

double ncc_reference(const ImageF& target, const ImageF& templ, int x, int y, bool* flat) {
    const int tw = templ.width, th = templ.height;
    const double n = double(tw) * double(th);
    double fm = 0.0, wm = 0.0;
    for (int t = 0; t < th; ++t)
        for (int u = 0; u < tw; ++u) {
            fm += templ.at(u, t);
            wm += target.at(x + u, y + t);
        }
    fm /= n;
    wm /= n;
    double sfw = 0.0, sff = 0.0, sww = 0.0;
    for (int t = 0; t < th; ++t)
        for (int u = 0; u < tw; ++u) {
            const double f = double(templ.at(u, t)) - fm, w = double(target.at(x + u, y + t)) - wm;
            sfw += f * w;
            sff += f * f;
            sww += w * w;
        }
    const bool is_flat_pair = is_flat(sff, n, fm) || is_flat(sww, n, wm);
    if (flat) *flat = is_flat_pair;
    if (is_flat_pair) return 0.0;
    return std::clamp(sfw / std::sqrt(sff * sww), -1.0, 1.0);
}

glm::dvec2 subpixel_offset(const NccMap& map, int bx, int by) {
    auto usable = [&](int x, int y) { return x >= 0 && y >= 0 && x < map.width && y < map.height && !map.is_flat(x, y); };
    const double c0 = map.at(bx, by);
    bool full = true;
    for (int j = -1; j <= 1; ++j)
        for (int i = -1; i <= 1; ++i) full = full && usable(bx + i, by + j);
    if (full) {
        // Least-squares f = a + b x + c y + d x^2 + e x y + g y^2 over the 3x3: the cross term
        // keeps tilted (oriented-structure) peaks from biasing the vertex.
        double sx = 0, sy = 0, sxy = 0, col_side = 0, col_mid = 0, row_side = 0, row_mid = 0;
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
                const double v = map.at(bx + i, by + j);
                sx += i * v;
                sy += j * v;
                sxy += i * j * v;
                (i ? col_side : col_mid) += v;
                (j ? row_side : row_mid) += v;
            }
        const double b = sx / 6.0, c = sy / 6.0, e = sxy / 4.0;
        const double d = col_side / 6.0 - col_mid / 3.0, g = row_side / 6.0 - row_mid / 3.0;
        const double det = 4.0 * d * g - e * e;
        if (d < 0.0 && det > 0.0) {
            const glm::dvec2 v(-(2.0 * g * b - e * c) / det, -(2.0 * d * c - e * b) / det);
            if (std::abs(v.x) <= 1.0 && std::abs(v.y) <= 1.0) return v;
        }
    }
    // Fallback: separable parabolas through the peak and its neighbours on each axis.
    auto vertex = [](double l, double c, double r) {
        const double d = l - 2.0 * c + r;
        if (!(d < 0.0)) return 0.0;
        return std::clamp(0.5 * (l - r) / d, -0.5, 0.5);
    };
    glm::dvec2 v(0.0);
    if (usable(bx - 1, by) && usable(bx + 1, by)) v.x = vertex(map.at(bx - 1, by), c0, map.at(bx + 1, by));
    if (usable(bx, by - 1) && usable(bx, by + 1)) v.y = vertex(map.at(bx, by - 1), c0, map.at(bx, by + 1));
    return v;
}

NccPeak find_peak(const NccMap& map, double exclusion_px) {
    NccPeak p;
    p.flat_template = map.flat_template;
    p.second_cc = -1.0;
    if (map.empty() || map.flat_template) return p;
    int bx = -1, by = -1;
    double best = -2.0;
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x)
            if (!map.is_flat(x, y) && map.at(x, y) > best) {
                best = map.at(x, y);
                bx = x;
                by = y;
            }
    if (bx < 0) return p;
    p.valid = true;
    p.x = map.origin_x + bx;
    p.y = map.origin_y + by;
    p.cc = best;

    p.subpixel = glm::dvec2(p.x, p.y) + subpixel_offset(map, bx, by);

    // Ambiguity: best local maximum outside the exclusion radius.
    const double ex2 = exclusion_px * exclusion_px;
    for (int y = 0; y < map.height; ++y)
        for (int x = 0; x < map.width; ++x) {
            if (map.is_flat(x, y)) continue;
            const double v = map.at(x, y);
            if (v <= p.second_cc) continue;
            const double ddx = x - bx, ddy = y - by;
            if (ddx * ddx + ddy * ddy <= ex2) continue;
            bool local_max = true;
            auto usable = [&](int x, int y) {
                return x >= 0 && y >= 0 && x < map.width && y < map.height && !map.is_flat(x, y);
            };
            for (int j = -1; j <= 1 && local_max; ++j)
                for (int i = -1; i <= 1; ++i)
                    if ((i || j) && usable(x + i, y + j) && map.at(x + i, y + j) > v) {
                        local_max = false;
                        break;
                    }
            if (local_max) {
                p.second_cc = v;
                p.second_x = map.origin_x + x;
                p.second_y = map.origin_y + y;
            }
        }
    return p;
}

}  // namespace lt
