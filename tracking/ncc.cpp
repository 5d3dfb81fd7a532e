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
    m.flat_template = ncc_is_flat(a2, n, fmean);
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
                if (ncc_is_flat(var_n, n, mean + local_mean)) {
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


}  // namespace lt
