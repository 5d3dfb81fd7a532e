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

// The target's crop under every candidate position, shifted by its own mean (in double) so sums
// stay small and exact.
struct ShiftedCrop {
    std::vector<double> ws;
    int cw = 0, ch = 0;
    double mean = 0.0;
};
ShiftedCrop mean_shifted_crop(const ImageF& target, const RectI& cand, int cw, int ch) {
    ShiftedCrop c{std::vector<double>(std::size_t(cw) * std::size_t(ch)), cw, ch, 0.0};
    for (int y = 0; y < ch; ++y)
        for (int x = 0; x < cw; ++x) {
            const double v = target.at(cand.x + x, cand.y + y);
            c.ws[std::size_t(y) * std::size_t(cw) + std::size_t(x)] = v;
            c.mean += v;
        }
    c.mean /= double(c.ws.size());
    for (double& v : c.ws) v -= c.mean;
    return c;
}

// The template minus its mean; a2 gets the sum of its squares.
std::vector<double> zero_mean_template(const ImageF& templ, double& fmean, double& a2) {
    std::vector<double> fz(templ.px.begin(), templ.px.end());
    fmean = 0.0;
    for (double v : fz) fmean += v;
    fmean /= double(fz.size());
    a2 = 0.0;
    for (double& v : fz) {
        v -= fmean;
        a2 += v * v;
    }
    return fz;
}

// The numerator at every position (OpenCV: its whole normalised CC, kept as its own value);
// Auto takes direct sums where they cost less than the Fourier transforms.
void numerators(NccMethod method, const ShiftedCrop& c, const std::vector<double>& fz, int tw, int th, int pw, int ph,
                std::vector<double>& num) {
    if (method == NccMethod::OpenCv) {
        cv::Mat wf, ff, r;
        cv::Mat(c.ch, c.cw, CV_64F, const_cast<double*>(c.ws.data())).convertTo(wf, CV_32F);
        cv::Mat(th, tw, CV_64F, const_cast<double*>(fz.data())).convertTo(ff, CV_32F);
        cv::matchTemplate(wf, ff, r, cv::TM_CCOEFF_NORMED);
        for (int y = 0; y < ph; ++y)
            for (int x = 0; x < pw; ++x) num[std::size_t(y) * std::size_t(pw) + std::size_t(x)] = r.at<float>(y, x);
        return;
    }
    const double direct_cost = double(tw) * double(th) * double(pw) * double(ph);
    const double mn = double(cv::getOptimalDFTSize(c.ch)) * double(cv::getOptimalDFTSize(c.cw));
    const double fourier_cost = 12.0 * mn * std::log2(std::max(2.0, mn));
    const bool direct = method == NccMethod::Direct || (method == NccMethod::Auto && direct_cost <= fourier_cost);
    if (direct)
        numerator_direct(c.ws, c.cw, fz, tw, th, pw, ph, num);
    else
        numerator_fourier(c.ws, c.cw, c.ch, fz, tw, th, pw, ph, num);
}

// Two-pass direct sums of the window at (x, y): exact where the SAT difference is not.
struct WindowSums {
    double mean = 0.0, var_n = 0.0, numer = 0.0;
};
WindowSums exact_window_sums(const ShiftedCrop& c, const std::vector<double>& fz, int tw, int th, int x, int y) {
    const double n = double(tw) * double(th);
    WindowSums w;
    for (int t = 0; t < th; ++t)
        for (int u = 0; u < tw; ++u) w.mean += c.ws[std::size_t(y + t) * std::size_t(c.cw) + std::size_t(x + u)];
    w.mean /= n;
    for (int t = 0; t < th; ++t)
        for (int u = 0; u < tw; ++u) {
            const double d = c.ws[std::size_t(y + t) * std::size_t(c.cw) + std::size_t(x + u)] - w.mean;
            w.var_n += d * d;
            w.numer += d * fz[std::size_t(t) * std::size_t(tw) + std::size_t(u)];
        }
    return w;
}

}  // namespace

NccMap ncc_map(const ImageF& target, const ImageF& templ, const RectI& candidates, NccMethod method) {
    NccMap m;
    if (target.empty() || templ.empty() || templ.width > target.width || templ.height > target.height) return m;
    const int tw = templ.width, th = templ.height;
    const RectI all{0, 0, target.width - tw + 1, target.height - th + 1};
    const RectI cand = candidates.empty() ? all : candidates.intersect(all);
    if (cand.empty()) return m;
    const int pw = cand.w, ph = cand.h;
    const double n = double(tw) * double(th);
    const ShiftedCrop crop = mean_shifted_crop(target, cand, pw + tw - 1, ph + th - 1);
    const SummedAreaTable sat(crop.ws.data(), crop.cw, crop.ch, 0.0);
    const double total_sq = sat.total_sq();
    double fmean = 0.0, a2 = 0.0;
    const std::vector<double> fz = zero_mean_template(templ, fmean, a2);

    m.width = pw;
    m.height = ph;
    m.origin_x = cand.x;
    m.origin_y = cand.y;
    m.flat_template = ncc_is_flat(a2, n, fmean);
    m.cc.assign(std::size_t(pw) * std::size_t(ph), 0.0);
    m.flat.assign(m.cc.size(), 0);
    std::vector<double> num(m.cc.size(), 0.0);
    if (!m.flat_template) numerators(method, crop, fz, tw, th, pw, ph, num);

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
                    const WindowSums w = exact_window_sums(crop, fz, tw, th, x, y);
                    var_n = w.var_n;
                    local_mean = w.mean;
                    if (method != NccMethod::OpenCv) numer = w.numer;  // OpenCV's own value stays its own
                }
                if (ncc_is_flat(var_n, n, crop.mean + local_mean)) {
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
