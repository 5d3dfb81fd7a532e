// The workstation's logic without a window: layout, scrubbing keys, playback, plot scrubbing,
// marking misses with notes (saved at every change), success rates.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/workstation.h"
#include "core/errors.h"
#include "support/test_support.h"

namespace lt {
namespace {

constexpr int kRows = 6;

CbctGeometry small_geometry() { return test::stack_geometry(64, 48, kRows, "p.mha"); }

std::vector<TrackRow> small_rows() {
    std::vector<TrackRow> rows;
    for (int k = 0; k < kRows; ++k) {
        TrackRow r;
        r.index = k;
        r.angle_deg = 90.0 - 10.0 * k;
        r.u_px = 25 + k;
        r.v_px = 20;
        r.cc_first = 0.9;
        r.cc_second = 0.8;
        r.status = "ok";
        r.first = RectI{10, 8, 30, 24};
        r.second = RectI{20 + 3 * k, 16, 10, 8};
        rows.push_back(r);
    }
    return rows;
}

std::vector<GroundTruthRow> small_truth() {
    std::vector<GroundTruthRow> t;
    for (int k = 0; k < kRows; ++k) {
        GroundTruthRow g;
        g.index = k;
        g.angle_deg = 90.0 - 10.0 * k;
        g.u_px = 25 + k + (k == 3 ? 10.0 : 0.3);  // projection 3 is 10 px off: 6.67 mm at the isocentre
        g.v_px = 20;
        t.push_back(g);
    }
    return t;
}

ImageF ramp(std::size_t k) {
    ImageF img(64, 48);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) img.at(x, y) = 0.01f * float(x) + 0.001f * float(k);
    return img;
}

struct Harness {
    // One folder per test: ctest runs tests in parallel processes.
    std::string dir = test::scratch_dir(std::string("view_ws_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::string ann = dir + "/annotations.json";
    int loads = 0;
    Workstation ws{SeriesData(small_geometry(), small_rows(), small_truth(), 2.0), ann, [this](std::size_t k) {
                       ++loads;
                       return ramp(k);
                   }};
    ui::Context ui;
    double now = 0;
    void frame() {
        ui.begin_frame(800, 600);
        ws.frame(ui, now);
        ui.end_frame();
    }
    void key(ui::Key k) {
        ui.input_key(k);
        frame();
    }
    void click(int x, int y) {
        ui.input_mouse_move(x, y);
        ui.input_mouse_button(true);
        frame();
        ui.input_mouse_button(false);
        frame();
    }
    nlohmann::json saved() const {
        std::ifstream in(ann);
        return nlohmann::json::parse(in);
    }
    // The on-screen text command whose text equals `s` (nullptr when absent).
    const ui::Command* find_text(std::string_view s) const {
        for (const auto& c : ui.commands().commands)
            if (c.type == ui::CommandType::Text && ui.commands().text_of(c) == s) return &c;
        return nullptr;
    }
};

TEST(ViewLayout, HandComputedPlacementAt800x600) {
    const WorkstationLayout L = WorkstationLayout::compute(800, 600, 1, 64, 48);
    // panel = min(380, 800/3) = 266 wide; plots = min(312, 200) high; header 26.
    EXPECT_EQ(L.panel, (ui::Rect{534, 0, 266, 600}));
    EXPECT_EQ(L.plot_area, (ui::Rect{0, 400, 534, 200}));
    EXPECT_EQ(L.image_area, (ui::Rect{0, 26, 534, 374}));
    // zoom = min(534/64, 374/48) = 374/48; centred horizontally: floor((534 - 64*zoom)/2) = 17.
    if (!(std::fabs(L.zoom - 374.0 / 48.0) < 1e-12)) ADD_FAILURE() << L.zoom;
    EXPECT_EQ(L.x0, 17.0);
    EXPECT_EQ(L.y0, 26.0);
    // Detector rect (20,16,10,8) -> x from floor(17 + 20*z) = 172 to floor(17 + 30*z) = 250.
    EXPECT_EQ(L.to_screen(RectI{20, 16, 10, 8}), (ui::Rect{172, 150, 78, 63}));
    int x, y;
    L.point_to_screen(0, 0, x, y);  // centre of pixel (0,0): 17 + 0.5*z = 20.9
    EXPECT_EQ(x, 20);
    EXPECT_EQ(y, 29);
    // HiDPI: everything doubles except what is fitted.
    const WorkstationLayout H = WorkstationLayout::compute(1600, 1200, 2, 64, 48);
    EXPECT_EQ(H.panel.w, 533);  // min(380*2, 1600/3)
    EXPECT_EQ(H.header.h, 52);
}

TEST(ViewWorkstation, ScrubbingKeysMoveThroughTheSeries) {
    Harness h;
    h.frame();
    EXPECT_EQ(h.ws.current_row(), 0u);
    EXPECT_EQ(h.loads, 1);
    h.key(ui::Key::Right);
    EXPECT_EQ(h.ws.current_row(), 1u);
    h.key(ui::Key::PageDown);
    EXPECT_EQ(h.ws.current_row(), 5u);  // +10 clamps at the last
    h.key(ui::Key::Left);
    EXPECT_EQ(h.ws.current_row(), 4u);
    h.key(ui::Key::PageUp);
    EXPECT_EQ(h.ws.current_row(), 0u);
    h.key(ui::Key::End);
    EXPECT_EQ(h.ws.current_row(), 5u);
    h.key(ui::Key::Home);
    EXPECT_EQ(h.ws.current_row(), 0u);
    h.key(ui::Key::Left);
    EXPECT_EQ(h.ws.current_row(), 0u);  // clamps at the first
    EXPECT_EQ(h.loads, 7);  // rows 0,1,5,4,0,5,0: one load per change, none when it stays
}

TEST(ViewWorkstation, PlaybackFollowsTheAcquisitionFrameRate) {
    Harness h;
    h.frame();
    EXPECT_DOUBLE_EQ(h.ws.data().frame_interval_s(), 0.2);
    h.key(ui::Key::Space);  // starts at now = 0
    h.now = 0.25;
    h.frame();
    EXPECT_EQ(h.ws.current_row(), 1u);
    h.now = 0.45;  // 0.45 s of play = two 0.2 s steps
    h.frame();
    EXPECT_EQ(h.ws.current_row(), 2u);
    h.now = 5.0;  // runs to the end and stops there
    h.frame();
    EXPECT_EQ(h.ws.current_row(), 5u);
    h.now = 6.0;
    h.key(ui::Key::Space);  // at the end, play restarts from the first
    EXPECT_EQ(h.ws.current_row(), 0u);
}

TEST(ViewWorkstation, MarkingMissesSavesAtEveryChangeAndCounts) {
    Harness h;
    h.frame();
    h.key(ui::Key::Right);
    h.key(ui::Key::Right);
    h.key(ui::Key::M);  // mark index 2
    auto j = h.saved();
    ASSERT_EQ(j["misses"].size(), 1u);
    EXPECT_EQ(j["misses"][0]["index"], 2);
    h.key(ui::Key::End);
    h.key(ui::Key::M);  // mark 5
    h.key(ui::Key::Left);
    h.key(ui::Key::M);  // mark 4
    EXPECT_EQ(h.saved()["misses"].size(), 3u);
    h.key(ui::Key::M);  // unmark 4
    j = h.saved();
    ASSERT_EQ(j["misses"].size(), 2u);
    EXPECT_EQ(j["misses"][1]["index"], 5);

    // Marked {2, 5}; automatic {3} (6.67 mm > 2 mm); disagreement = {2, 3, 5}.
    const MissCounts c = h.ws.data().counts(h.ws.annotations());
    EXPECT_EQ(c.marked, 2u);
    EXPECT_EQ(c.automatic, 1u);
    EXPECT_EQ(c.disagree, 3u);
    if (!(std::fabs(c.success_rate() - 4.0 / 6.0) < 1e-12)) ADD_FAILURE() << c.success_rate();
    if (!(std::fabs(h.ws.data().error_mm(3) - 10.0 * 1000.0 / 1500.0) < 1e-9)) ADD_FAILURE() << h.ws.data().error_mm(3);
    // The panel shows the live rate.
    h.frame();
    EXPECT_TRUE(h.find_text("Success rate 66.7%  (4/6)"));
    EXPECT_TRUE(h.find_text("Marked vs automatic disagree: 3"));
}

TEST(ViewWorkstation, TypingANoteMarksAndSavesIt) {
    Harness h;
    h.frame();
    const ui::Command* label = h.find_text("Note");
    ASSERT_TRUE(label);
    // The note field is the second column of the label's row.
    h.click(label->rect.x + 44 + 30, label->rect.y + 4);
    ASSERT_TRUE(h.ui.text_focused());
    h.ui.input_text("rib");
    h.frame();
    h.ui.input_text(" shadow");
    h.ui.input_key(ui::Key::M);  // typed into the note, not a shortcut
    h.ui.input_text("m");
    h.frame();
    auto j = h.saved();
    ASSERT_EQ(j["misses"].size(), 1u);
    EXPECT_EQ(j["misses"][0]["index"], 0);
    EXPECT_EQ(j["misses"][0]["note"], "rib shadowm");
    h.key(ui::Key::Enter);
    EXPECT_FALSE(h.ui.text_focused());
    h.key(ui::Key::Right);  // keys scrub again once the note is done
    EXPECT_EQ(h.ws.current_row(), 1u);
}

TEST(ViewWorkstation, PlotClickScrubsToTheNearestAngle) {
    Harness h;
    h.frame();
    const WorkstationLayout L = WorkstationLayout::compute(800, 600, 1, 64, 48);
    // The axis follows the scan (90 deg down to 40): left end = row 0, right end = row 5.
    const int y = L.plot_area.y + 40;
    h.click(L.plot_area.x + L.plot_area.w - 10, y);
    EXPECT_EQ(h.ws.current_row(), 5u);
    h.click(L.plot_area.x + 70, y);
    EXPECT_EQ(h.ws.current_row(), 0u);
}

TEST(ViewWorkstation, OverlaysAreDrawnWhereTheDetectorSaysAndToggleOff) {
    Harness h;
    h.frame();
    const WorkstationLayout L = WorkstationLayout::compute(800, 600, 1, 64, 48);
    const ui::Rect want = L.to_screen(RectI{20, 16, 10, 8});
    auto has_yellow_edge = [&] {
        for (const auto& c : h.ui.commands().commands)
            if (c.type == ui::CommandType::Rect && c.color == palette::kTumorBox && c.rect == (ui::Rect{want.x, want.y, want.w, 2}))
                return true;
        return false;
    };
    EXPECT_TRUE(has_yellow_edge());
    h.ws.toggles.tumor_box = false;
    h.frame();
    EXPECT_FALSE(has_yellow_edge());
}

TEST(ViewWorkstation, CorruptAnnotationsRefuseToOpenAndStayUntouched) {
    const std::string dir = test::scratch_dir("view_ws_corrupt");
    const std::string ann = dir + "/annotations.json";
    { std::ofstream(ann) << "{\"misses\": [{\"index\": 2}"; }
    EXPECT_THROW(Workstation(SeriesData(small_geometry(), small_rows(), {}, 2.0), ann, ramp), InputError);
    std::ifstream in(ann);
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(s, "{\"misses\": [{\"index\": 2}");
}

TEST(ViewWorkstation, ABadProjectionIsShownAsAnErrorNotACrash) {
    const std::string dir = test::scratch_dir("view_ws_badproj");
    Workstation ws(SeriesData(small_geometry(), small_rows(), {}, 2.0), dir + "/annotations.json",
                   [](std::size_t) -> ImageF { throw InputError("p.mha", "truncated"); });
    ui::Context ui;
    ui.begin_frame(800, 600);
    ws.frame(ui, 0);
    ui.end_frame();
    bool shown = false;
    for (const auto& c : ui.commands().commands)
        if (c.type == ui::CommandType::Text && ui.commands().text_of(c).find("p.mha: truncated") != std::string_view::npos)
            shown = true;
    EXPECT_TRUE(shown);
}

}  // namespace
}  // namespace lt

namespace lt {
namespace {

TEST(ViewWorkstation, TrackerImagesShowAsBlendCheckerboardAndInset) {
    Harness h;
    auto imgs = std::make_shared<TrackImages>();
    imgs->drr_window = ImageF(30, 24, 1.0f);
    imgs->drr_window.at(0, 0) = 2.0f;
    imgs->intensified = ImageF(12, 10, 0.5f);
    imgs->intensified.at(3, 3) = 1.5f;
    imgs->ncc_first = ImageF(5, 5, 0.2f);
    imgs->ncc_first.at(2, 2) = 0.9f;
    imgs->ncc_first_at = RectI{23, 18, 5, 5};
    imgs->ncc_second = ImageF(4, 3, 0.1f);
    h.ws.set_images_lookup([&](int index) { return index == 0 ? imgs : nullptr; });
    h.frame();
    auto updates = h.ws.take_image_updates();
    std::vector<int> ids;
    for (auto& [id, img] : updates) ids.push_back(id);
    EXPECT_EQ(ids, (std::vector<int>{kProjectionTextureId, kDrrWindowTextureId, kIntensifiedTextureId, kNccFirstTextureId,
                                     kNccSecondTextureId}));
    EXPECT_TRUE(h.ws.take_image_updates().empty());  // nothing changed since

    auto images_with = [&](int id) {
        std::vector<ui::Command> out;
        for (const auto& c : h.ui.commands().commands)
            if (c.type == ui::CommandType::Image && c.texture_id == id) out.push_back(c);
        return out;
    };
    EXPECT_TRUE(images_with(kDrrWindowTextureId).empty());  // off by default
    h.ws.toggles.drr_blend = true;
    h.frame();
    auto blend = images_with(kDrrWindowTextureId);
    ASSERT_EQ(blend.size(), 1u);
    EXPECT_EQ(blend[0].color.a, 128);
    const WorkstationLayout L = WorkstationLayout::compute(800, 600, 1, 64, 48);
    EXPECT_EQ(blend[0].rect, L.to_screen(RectI{10, 8, 30, 24}));  // at the found matching window

    h.ws.toggles.drr_blend = false;
    h.ws.toggles.drr_checker = true;
    h.frame();
    auto tiles = images_with(kDrrWindowTextureId);
    ASSERT_EQ(tiles.size(), 18u);  // half of 6 x 6
    float covered = 0;
    for (const auto& c : tiles) {
        covered += (c.u1 - c.u0) * (c.v1 - c.v0);
        EXPECT_EQ(c.color.a, 255);
    }
    if (!(std::fabs(covered - 0.5f) < 1e-5f)) ADD_FAILURE() << covered;

    h.ws.toggles.intensified = true;
    h.frame();
    auto inset = images_with(kIntensifiedTextureId);
    ASSERT_EQ(inset.size(), 1u);
    EXPECT_EQ(inset[0].colormap, ui::Colormap::Grey);

    h.ws.toggles.ncc_first = true;
    h.ws.toggles.ncc_second = true;
    h.frame();
    auto heat = images_with(kNccFirstTextureId);
    ASSERT_EQ(heat.size(), 1u);
    EXPECT_EQ(heat[0].colormap, ui::Colormap::Heat);
    EXPECT_EQ(heat[0].rect, L.to_screen(RectI{23, 18, 5, 5}));  // one map pixel per detector pixel
    // The heat scale spans the map's range: 0.2 .. 0.9.
    if (!(std::fabs(heat[0].level - 0.55f) < 1e-6f && std::fabs(heat[0].window - 0.7f) < 1e-6f))
        ADD_FAILURE() << heat[0].level << " " << heat[0].window;
    EXPECT_EQ(images_with(kNccSecondTextureId).size(), 1u);

    h.key(ui::Key::Right);  // projection 1 has no images: nothing drawn, nothing stale
    EXPECT_TRUE(images_with(kDrrWindowTextureId).empty());
    EXPECT_TRUE(images_with(kIntensifiedTextureId).empty());
    EXPECT_TRUE(images_with(kNccFirstTextureId).empty());
}

}  // namespace
}  // namespace lt
