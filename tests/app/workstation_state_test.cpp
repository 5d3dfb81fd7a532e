// The workstation's small value types (playback clock, window/level fits, actions and their
// shortcuts), ui::Key's letters, and the UI library's layering (its core has no GL).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include "app/workstation.h"
#include "app/workstation_script.h"
#include "app/workstation_state.h"
#include "core/errors.h"
#include "support/test_support.h"

namespace lt {
namespace {

TEST(PlaybackClock, AdvancesWholeFrameIntervalsAndStopsAtTheLast) {
    PlaybackClock clock;
    std::size_t frame = 0;
    const double dt = 0.1;
    clock.tick(5.0, dt, frame, 4);  // paused: time passes, nothing moves
    EXPECT_EQ(frame, 0u);
    clock.toggle(5.0, frame, 4);    // time before the press does not count
    EXPECT_TRUE(clock.playing());
    clock.tick(5.05, dt, frame, 4);
    EXPECT_EQ(frame, 0u);           // half an interval
    clock.tick(5.25, dt, frame, 4);
    EXPECT_EQ(frame, 2u);           // 0.25 s: two whole intervals
    clock.tick(9.0, dt, frame, 4);
    EXPECT_EQ(frame, 4u);           // never past the last
    EXPECT_FALSE(clock.playing());  // and stopped there
    clock.toggle(9.0, frame, 4);    // play from the last starts again at the first
    EXPECT_EQ(frame, 0u);
    EXPECT_TRUE(clock.playing());
    clock.toggle(9.0, frame, 4);
    EXPECT_FALSE(clock.playing());
}

TEST(WindowLevelFit, NccRangeSpansTheMapOrMinusOneToOneWhenFlat) {
    ImageF m(3, 1);
    m.px = {0.2f, std::nanf(""), 0.8f};
    const WindowLevel wl = fit_ncc_range(m);
    EXPECT_NEAR(wl.level, 0.5f, 1e-6f);
    EXPECT_NEAR(wl.window, 0.6f, 1e-6f);
    m.px = {0.4f, 0.4f, 0.4f};
    const WindowLevel flat = fit_ncc_range(m);
    EXPECT_EQ(flat.level, 0.f);
    EXPECT_EQ(flat.window, 2.f);
}

TEST(WindowLevelFit, ProjectionDisplayRangeIgnoresNonFinite) {
    ImageF img(4, 1);
    img.px = {1.f, std::numeric_limits<float>::infinity(), -2.f, std::nanf("")};
    ProjectionDisplay d;
    d.fit_to(img);
    EXPECT_EQ(d.min, -2.f);
    EXPECT_EQ(d.max, 1.f);
    EXPECT_TRUE(d.fit.window > 0.f);
}

TEST(UiKeys, LettersAreKeyCodesAndScriptsNameAnyLetter) {
    EXPECT_EQ(ui::letter_key('a'), ui::Key::A);
    EXPECT_EQ(ui::letter_key('M'), ui::Key::M);
    EXPECT_EQ(ui::letter_key('z'), ui::Key::Z);
    EXPECT_FALSE(ui::letter_key('1').has_value());
    EXPECT_FALSE(ui::letter_key('[').has_value());
    const auto steps = parse_script("key q\nkey HOME\n", "s.txt");
    ASSERT_EQ(steps.size(), 2u);
    EXPECT_EQ(steps[0].key, ui::Key::Q);
    EXPECT_EQ(steps[1].key, ui::Key::Home);
    EXPECT_THROW(parse_script("key QQ\n", "s.txt"), InputError);
}

TEST(WorkstationShortcuts, EachKeyMapsToOneAction) {
    const auto& keys = workstation_shortcuts();
    auto action_of = [&](ui::Key k) -> const Action* {
        const Action* found = nullptr;
        for (const Shortcut& s : keys)
            if (s.key == k) {
                EXPECT_EQ(found, nullptr) << "key bound twice";
                found = &s.action;
            }
        return found;
    };
    ASSERT_NE(action_of(ui::Key::M), nullptr);
    EXPECT_EQ(action_of(ui::Key::M)->kind, Action::Kind::ToggleMiss);
    ASSERT_NE(action_of(ui::Key::PageUp), nullptr);
    EXPECT_EQ(action_of(ui::Key::PageUp)->kind, Action::Kind::Step);
    EXPECT_EQ(action_of(ui::Key::PageUp)->amount, -10);
    EXPECT_EQ(action_of(ui::Key::A), nullptr);  // unbound letters do nothing
}

TEST(WorkstationActions, ApplyClampsStepsAndSelectsAndRerunsOnlyWithATracker) {
    const std::string dir = test::scratch_dir("ws_actions");
    std::vector<TrackRow> rows;
    for (int k = 0; k < 5; ++k) {
        TrackRow r;
        r.index = 10 + k;
        r.angle_deg = 90.0 - k;
        r.u_px = 20, r.v_px = 20;
        r.status = "ok";
        rows.push_back(r);
    }
    Workstation ws(SeriesData(test::stack_geometry(64, 48, 15, "p.mha"), rows, {}, 2.0), dir + "/annotations.json",
                   [](std::size_t) { return ImageF(64, 48); });
    ws.apply({Action::Kind::Step, -3}, 0.0);
    EXPECT_EQ(ws.current_row(), 0u);
    ws.apply({Action::Kind::Step, +3}, 0.0);
    EXPECT_EQ(ws.current_row(), 3u);
    ws.apply({Action::Kind::Step, +30}, 0.0);
    EXPECT_EQ(ws.current_row(), 4u);
    ws.apply({Action::Kind::Select, 1}, 0.0);
    EXPECT_EQ(ws.current_row(), 1u);
    ws.apply({Action::Kind::Export, 0}, 0.0);
    EXPECT_EQ(ws.take_export_request(), 11);
    EXPECT_FALSE(ws.take_export_request().has_value());
    ws.apply({Action::Kind::Rerun, 0}, 0.0);
    EXPECT_FALSE(ws.take_rerun_request().has_value());  // no tracker: nothing to re-run
    Workstation::TrackingStatus st;
    st.active = true;
    ws.set_tracking_status(st);
    ws.apply({Action::Kind::Rerun, 0}, 0.0);
    const auto rr = ws.take_rerun_request();
    ASSERT_TRUE(rr.has_value());
    EXPECT_EQ(rr->first_index, 11u);
    ws.apply({Action::Kind::ToggleMiss, 0}, 0.0);
    EXPECT_TRUE(ws.annotations().is_miss(11));
    ws.apply({Action::Kind::Last, 0}, 0.0);
    ws.apply({Action::Kind::PrevMiss, 0}, 0.0);
    EXPECT_EQ(ws.current_row(), 1u);
}

TEST(WorkstationPanels, AnAddedSectionIsDrawnInThePanelWithTheCurrentRow) {
    const std::string dir = test::scratch_dir("ws_sections");
    std::vector<TrackRow> rows(3);
    for (int k = 0; k < 3; ++k) rows[k].index = k, rows[k].angle_deg = 90.0 - k, rows[k].status = "ok";
    Workstation ws(SeriesData(test::stack_geometry(64, 48, 3, "p.mha"), rows, {}, 2.0), dir + "/annotations.json",
                   [](std::size_t) { return ImageF(64, 48); });
    std::size_t seen = 99;
    ws.add_panel_section([&](ui::Context& ui, const SeriesData& data, std::size_t row) {
        seen = row;
        ui.label("extra section of " + std::to_string(data.size()));
    });
    ui::Context ui;
    ws.apply({Action::Kind::Last, 0}, 0.0);
    ui.begin_frame(1000, 1400);  // tall enough for the whole panel
    ws.frame(ui, 0.0);
    ui.end_frame();
    EXPECT_EQ(seen, 2u);
    const WorkstationLayout L = WorkstationLayout::compute(1000, 1400, 1, 64, 48);
    bool found = false;
    for (const auto& c : ui.commands().commands)
        if (c.type == ui::CommandType::Text && ui.commands().text_of(c) == "extra section of 3")
            found = L.panel.contains(c.rect.x, c.rect.y);
    EXPECT_TRUE(found);
}

// Dear ImGui's split: the UI core knows no GL and no window; only its backend does.
TEST(UiLayering, TheUiCoreIncludesNoGlAndNothingOfTheAppOutsideIt) {
    const std::filesystem::path ui_dir = std::filesystem::path(LT_SOURCE_DIR) / "app" / "ui";
    const std::regex include(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(ui_dir)) {
        const std::string ext = e.path().extension().string();
        if (ext != ".h" && ext != ".cpp") continue;
        ++files;
        std::ifstream in(e.path());
        std::string line;
        while (std::getline(in, line)) {
            std::smatch m;
            if (!std::regex_search(line, m, include)) continue;
            const std::string inc = m[1];
            const bool app_outside_ui = inc.rfind("app/", 0) == 0 && inc.rfind("app/ui/", 0) != 0;
            const bool gl = inc.rfind("GL/", 0) == 0 || inc.rfind("GLFW/", 0) == 0 || inc.rfind("EGL/", 0) == 0 ||
                            inc.rfind("renderer/", 0) == 0;
            EXPECT_FALSE(app_outside_ui || gl) << e.path().filename() << " includes " << inc;
        }
    }
    EXPECT_GT(files, 5);
}

}  // namespace
}  // namespace lt
