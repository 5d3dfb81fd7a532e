// The --script format and its frame-by-frame replay.
#include <gtest/gtest.h>

#include "app/workstation_script.h"
#include "core/errors.h"

namespace lt {
namespace {

TEST(ViewScript, ParsesEveryCommand) {
    const auto steps = parse_script(
        "# comment\n\nkey right\nclick 10 20\ndrag 1 2 3 4\nmove 5 6\ntype a note, with spaces\n"
        "wait_frames 3\nwait_tracking\nscreenshot out/s.png\nquit\n",
        "s.txt");
    ASSERT_EQ(steps.size(), 9u);
    EXPECT_EQ(steps[0].kind, ScriptStep::Kind::Key);
    EXPECT_EQ(steps[0].key, ui::Key::Right);
    EXPECT_EQ(steps[0].line, 3);
    EXPECT_EQ(steps[1].kind, ScriptStep::Kind::Click);
    EXPECT_EQ(steps[1].x0, 10);
    EXPECT_EQ(steps[1].y0, 20);
    EXPECT_EQ(steps[2].x1, 3);
    EXPECT_EQ(steps[2].y1, 4);
    EXPECT_EQ(steps[4].text, "a note, with spaces");
    EXPECT_EQ(steps[5].frames, 3);
    EXPECT_EQ(steps[6].kind, ScriptStep::Kind::WaitTracking);
    EXPECT_EQ(steps[7].text, "out/s.png");
    EXPECT_EQ(steps[8].kind, ScriptStep::Kind::Quit);
}

TEST(ViewScript, ErrorsNameTheLine) {
    const char* bad[] = {"key FLY", "click 1", "click 1 2 3", "wait_frames -1", "wait_frames x", "screenshot",
                         "zoom 2", "drag 1 2 3", "click 99999999 1", "key M extra", "wait_tracking 3"};
    for (const char* b : bad) {
        try {
            parse_script(std::string("key LEFT\n") + b + "\n", "s.txt");
            ADD_FAILURE() << "accepted: " << b;
        } catch (const InputError& e) {
            EXPECT_EQ(e.file(), "s.txt");
            EXPECT_NE(std::string(e.what()).find("line 2:"), std::string::npos) << e.what();
        }
    }
}

TEST(ViewScript, ClickSpansTwoFramesAndScalesToFramebufferPixels) {
    ScriptPlayer p(parse_script("click 10 20\n", "s"));
    ui::Context ui;
    auto a = p.feed(ui, 2.0);
    ui.begin_frame(100, 100);
    EXPECT_TRUE(ui.mouse_pressed());
    EXPECT_EQ(ui.mouse_x(), 20);  // window coordinates x pixel ratio
    EXPECT_EQ(ui.mouse_y(), 40);
    ui.end_frame();
    EXPECT_FALSE(a.quit);
    a = p.feed(ui, 2.0);
    ui.begin_frame(100, 100);
    EXPECT_FALSE(ui.mouse_down());
    ui.end_frame();
    EXPECT_TRUE(a.quit);  // the script's end closes the view
}

TEST(ViewScript, WaitsCountFramesAndTracking) {
    ScriptPlayer p(parse_script("wait_frames 3\nwait_tracking\nscreenshot x.png\n", "s"));
    ui::Context ui;
    int frames = 0;
    ScriptPlayer::FrameActions a;
    for (; frames < 3; ++frames) EXPECT_FALSE(p.feed(ui, 1.0).quit);
    for (int busy = 0; busy < 5; ++busy) {
        a = p.feed(ui, 1.0, true);
        EXPECT_TRUE(a.screenshot.empty());
    }
    a = p.feed(ui, 1.0, false);  // idle: wait_tracking completes this frame
    EXPECT_TRUE(a.screenshot.empty());
    a = p.feed(ui, 1.0, false);
    EXPECT_EQ(a.screenshot, "x.png");
    EXPECT_FALSE(a.quit);  // the screenshot frame is drawn first
    EXPECT_TRUE(p.feed(ui, 1.0).quit);
}

}  // namespace
}  // namespace lt
