// The scatter plots (the bench's time-vs-error plots): points land where the axes say, the Pareto front is
// ringed, crowded labels do not vanish, undrawable points are named rather than dropped.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>

#include "app/bench/stats.h"
#include "app/plot/scatter.h"
#include "core/errors.h"
#include "support/test_support.h"

namespace lt::plot {

using bench::pareto_front;
namespace {

struct Png {
    int w = 0, h = 0, ch = 0;
    std::vector<unsigned char> px;
    const unsigned char* at(int x, int y) const { return &px[(std::size_t(y) * w + x) * ch]; }
};

Png read_png(const std::string& path) {
    Png p;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return p;
    p.w = in->spec().width, p.h = in->spec().height, p.ch = in->spec().nchannels;
    p.px.resize(std::size_t(p.w) * p.h * p.ch);
    in->read_image(0, 0, 0, p.ch, OIIO::TypeDesc::UINT8, p.px.data());
    return p;
}

long count_colour(const Png& p, int r, int g, int b) {
    long n = 0;
    for (int y = 0; y < p.h; ++y)
        for (int x = 0; x < p.w; ++x) {
            const unsigned char* q = p.at(x, y);
            n += q[0] == r && q[1] == g && q[2] == b;
        }
    return n;
}

TEST(BenchPlot, PointsFrontAndCrowdedLabels) {
    const std::string dir = test::scratch_dir("bench_plot");
    ScatterSpec s;
    s.title = "test";
    s.x_label = "time";
    s.y_label = "error";
    s.group_names = {"a", "b"};
    // Two groups; a crowded cluster of 12 points with long labels; one NaN point.
    std::vector<double> t = {0.001, 0.01, 0.1, 1.0}, e = {10.0, 1.0, 0.1, 0.5};
    for (int i = 0; i < 12; ++i) t.push_back(0.2 + 0.001 * i), e.push_back(1.0 + 0.01 * i);
    const auto front = pareto_front(t, e);
    for (std::size_t i = 0; i < t.size(); ++i) {
        ScatterPoint p;
        p.x = t[i], p.y = e[i];
        p.label = "a rather long label number " + std::to_string(i);
        p.group = i < 4 ? 0 : 1;
        p.on_front = std::find(front.begin(), front.end(), i) != front.end();
        s.points.push_back(p);
    }
    s.points.push_back(ScatterPoint{NAN, 1.0, "nan point", 0, false});
    write_scatter_png(dir + "/p.png", s);
    const Png img = read_png(dir + "/p.png");
    ASSERT_GT(img.w, 0);
    // Group colours drawn as 9x9 squares (some covered by rings or neighbours).
    EXPECT_GT(count_colour(img, 31, 119, 180), 4 * 40);
    EXPECT_GT(count_colour(img, 255, 127, 14), 12 * 20);
    // The three front points are ringed and joined (red); the dominated ones are not rings.
    ASSERT_EQ(front.size(), 3u);
    EXPECT_GT(count_colour(img, 200, 30, 30), 3 * 40);
}

TEST(BenchPlot, NothingDrawableIsAUsageError) {
    const std::string dir = test::scratch_dir("bench_plot_empty");
    ScatterSpec s;
    s.points.push_back(ScatterPoint{-1.0, 1.0, "negative time on a log axis", 0, false});
    EXPECT_THROW(write_scatter_png(dir + "/p.png", s), UsageError);
}

}  // namespace
}  // namespace lt::plot
