// The immediate-mode UI core without GL: IDs, command list, hot/active logic, widgets, overflow.
#include <gtest/gtest.h>

#include <cmath>

#include "app/ui/font.h"
#include "app/ui/ui.h"

namespace lt::ui {
namespace {

// Runs one frame with a panel covering the whole 400x300 area and calls `body` inside it.
template <class F>
void frame(Context& ui, F&& body) {
    ui.begin_frame(400, 300);
    ui.begin_panel(Rect{0, 0, 400, 300}, false);
    body();
    ui.end_panel();
    ui.end_frame();
}

TEST(UiIds, Fnv1aMatchesPublishedVectors) {
    // Test vectors of the FNV-1a 32-bit reference (Fowler/Noll/Vo).
    EXPECT_EQ(fnv1a("", 0), 0x811c9dc5u);
    EXPECT_EQ(fnv1a("a", 1), 0xe40c292cu);
    EXPECT_EQ(fnv1a("foobar", 6), 0xbf9cf968u);
    Context ui;
    EXPECT_EQ(ui.get_id("foobar"), 0xbf9cf968u);  // empty stack: plain FNV-1a
}

TEST(UiIds, StackMakesRepeatedLabelsDistinctAndPopRestores) {
    Context ui;
    ui.begin_frame(100, 100);
    const Id top = ui.get_id("ok");
    ui.push_id(1);
    const Id in1 = ui.get_id("ok");
    ui.pop_id();
    ui.push_id(2);
    const Id in2 = ui.get_id("ok");
    ui.pop_id();
    EXPECT_NE(top, in1);
    EXPECT_NE(in1, in2);
    EXPECT_EQ(ui.get_id("ok"), top);
    EXPECT_EQ(ui.id_depth(), 0u);
    // The pushed seed is FNV-1a continued over the bytes of the index.
    int one = 1;
    const Id seed = fnv1a(&one, sizeof one);
    EXPECT_EQ(in1, fnv1a("ok", 2, seed));
    ui.pop_id();  // popping an empty stack is harmless
    EXPECT_EQ(ui.id_depth(), 0u);
    ui.end_frame();
}

TEST(UiCommands, RecordsRectsTextClipAndImage) {
    Context ui;
    ui.begin_frame(200, 100);
    ui.draw_rect(Rect{1, 2, 30, 40}, Color{10, 20, 30, 255});
    ui.draw_text(5, 6, "hi", Color{1, 2, 3, 255});
    ui.push_clip(Rect{0, 0, 50, 50});
    ui.draw_rect(Rect{100, 60, 10, 10}, Color{});  // fully outside the clip: culled
    ui.draw_image(Rect{0, 0, 20, 20}, 7, 0.5f, 2.0f, Colormap::Heat, 128);
    ui.pop_clip();
    ui.draw_line(0, 0, 10, 5, Color{9, 9, 9, 255}, 2);
    ui.end_frame();
    const auto& cl = ui.commands();
    ASSERT_EQ(cl.commands.size(), 6u);
    EXPECT_EQ(cl.commands[0].type, CommandType::Rect);
    EXPECT_EQ(cl.commands[0].rect, (Rect{1, 2, 30, 40}));
    EXPECT_EQ(cl.commands[0].color, (Color{10, 20, 30, 255}));
    EXPECT_EQ(cl.commands[1].type, CommandType::Text);
    EXPECT_EQ(cl.text_of(cl.commands[1]), "hi");
    EXPECT_EQ(cl.commands[1].rect, (Rect{5, 6, 16, 16}));
    EXPECT_EQ(cl.commands[2].type, CommandType::Clip);
    EXPECT_EQ(cl.commands[2].rect, (Rect{0, 0, 50, 50}));
    EXPECT_EQ(cl.commands[3].type, CommandType::Image);
    EXPECT_EQ(cl.commands[3].texture_id, 7);
    EXPECT_EQ(cl.commands[3].colormap, Colormap::Heat);
    EXPECT_EQ(cl.commands[3].color.a, 128);
    EXPECT_FLOAT_EQ(cl.commands[3].window, 2.0f);
    EXPECT_EQ(cl.commands[4].type, CommandType::Clip);
    EXPECT_GT(cl.commands[4].rect.w, 100000);  // back to unclipped
    EXPECT_EQ(cl.commands[5].type, CommandType::Line);
    EXPECT_EQ(cl.commands[5].thickness, 2);
    EXPECT_FALSE(cl.overflowed);
}

TEST(UiCommands, OverflowIsFlaggedNotFatal) {
    ContextConfig cfg;
    cfg.max_commands = 10;
    cfg.max_text_bytes = 8;
    Context ui(cfg);
    ui.begin_frame(100, 100);
    for (int i = 0; i < 25; ++i) ui.draw_rect(Rect{i, 0, 1, 1}, Color{});
    ui.end_frame();
    EXPECT_EQ(ui.commands().commands.size(), 10u);
    EXPECT_TRUE(ui.commands().overflowed);
    EXPECT_EQ(ui.commands().commands.capacity(), 10u);  // never grew

    ui.begin_frame(100, 100);
    ui.draw_text(0, 0, "12345", Color{});
    ui.draw_text(0, 20, "67890", Color{});  // text arena holds 8 bytes: dropped
    ui.end_frame();
    EXPECT_EQ(ui.commands().commands.size(), 1u);
    EXPECT_TRUE(ui.commands().overflowed);

    ui.begin_frame(100, 100);
    ui.draw_rect(Rect{0, 0, 1, 1}, Color{});
    ui.end_frame();
    EXPECT_FALSE(ui.commands().overflowed);  // flag is per frame
}

TEST(UiLayout, RowsSplitFixedAndFillColumns) {
    Context ui;
    ui.begin_frame(400, 300);
    ui.begin_panel(Rect{10, 20, 300, 200}, false);
    ui.layout_row({100, 0}, 30);
    const Rect a = ui.layout_next(), b = ui.layout_next(), c = ui.layout_next();
    ui.end_panel();
    ui.end_frame();
    const int pad = ui.style().padding, gap = ui.style().spacing;
    EXPECT_EQ(a, (Rect{10 + pad, 20 + pad, 100, 30}));
    EXPECT_EQ(b, (Rect{10 + pad + 100 + gap, 20 + pad, 300 - 2 * pad - gap - 100, 30}));
    EXPECT_EQ(c.y, 20 + pad + 30 + gap);  // wraps to the next row
    EXPECT_EQ(c.x, a.x);
}

TEST(UiButton, ClicksOnlyOnPressAndReleaseInside) {
    Context ui;
    Rect r;
    bool clicked = false;
    frame(ui, [&] { clicked = ui.button("Go"); r = ui.last_rect(); });
    ASSERT_FALSE(r.empty());
    const int cx = r.x + r.w / 2, cy = r.y + r.h / 2;

    ui.input_mouse_move(cx, cy);
    ui.input_mouse_button(true);
    frame(ui, [&] { clicked = ui.button("Go"); });
    EXPECT_FALSE(clicked);  // press alone does not click
    EXPECT_EQ(ui.active(), ui.get_id("Go"));
    ui.input_mouse_button(false);
    frame(ui, [&] { clicked = ui.button("Go"); });
    EXPECT_TRUE(clicked);

    // Press inside, release outside: no click.
    ui.input_mouse_button(true);
    frame(ui, [&] { clicked = ui.button("Go"); });
    ui.input_mouse_move(r.x + r.w + 50, cy + 100);
    ui.input_mouse_button(false);
    frame(ui, [&] { clicked = ui.button("Go"); });
    EXPECT_FALSE(clicked);

    // Press outside, release inside: no click.
    ui.input_mouse_button(true);
    frame(ui, [&] { clicked = ui.button("Go"); });
    ui.input_mouse_move(cx, cy);
    ui.input_mouse_button(false);
    frame(ui, [&] { clicked = ui.button("Go"); });
    EXPECT_FALSE(clicked);

    // Press and release fed within one frame still click.
    ui.input_mouse_button(true);
    ui.input_mouse_button(false);
    frame(ui, [&] { clicked = ui.button("Go"); });
    EXPECT_TRUE(clicked);
}

TEST(UiButton, DrawsItsLabel) {
    Context ui;
    frame(ui, [&] { ui.button("Export"); });
    bool found = false;
    for (const Command& c : ui.commands().commands)
        if (c.type == CommandType::Text && ui.commands().text_of(c) == "Export") found = true;
    EXPECT_TRUE(found);
}

TEST(UiToggle, FlipsOnClick) {
    Context ui;
    bool v = false;
    Rect r;
    frame(ui, [&] { ui.toggle("Box", v); r = ui.last_rect(); });
    ui.input_mouse_move(r.x + 2, r.y + 2);
    ui.input_mouse_button(true);
    frame(ui, [&] { ui.toggle("Box", v); });
    EXPECT_FALSE(v);
    ui.input_mouse_button(false);
    bool flipped = false;
    frame(ui, [&] { flipped = ui.toggle("Box", v); });
    EXPECT_TRUE(flipped);
    EXPECT_TRUE(v);
}

TEST(UiSlider, DragMapsMousePositionLinearly) {
    Context ui;
    float v = 0.25f;
    Rect r;
    frame(ui, [&] { ui.slider("W", v, -1.f, 3.f); r = ui.last_rect(); });
    EXPECT_FLOAT_EQ(v, 0.25f);  // untouched without input
    ui.input_mouse_move(r.x, r.y + 1);
    ui.input_mouse_button(true);
    frame(ui, [&] { ui.slider("W", v, -1.f, 3.f); });
    EXPECT_FLOAT_EQ(v, -1.f);
    // Dragging keeps control even outside the slider's rectangle.
    const int mx = r.x + (r.w - 1) / 4;
    ui.input_mouse_move(mx, r.y + 200);
    bool changed = false;
    frame(ui, [&] { changed = ui.slider("W", v, -1.f, 3.f); });
    EXPECT_TRUE(changed);
    const float want = -1.f + 4.f * float(mx - r.x) / float(r.w - 1);
    if (!(std::fabs(v - want) < 1e-5f)) ADD_FAILURE() << v << " vs " << want;
    ui.input_mouse_move(r.x + r.w + 500, r.y);
    frame(ui, [&] { ui.slider("W", v, -1.f, 3.f); });
    EXPECT_FLOAT_EQ(v, 3.f);  // clamped
    ui.input_mouse_button(false);
    frame(ui, [&] { ui.slider("W", v, -1.f, 3.f); });
    ui.input_mouse_move(r.x, r.y);
    frame(ui, [&] { ui.slider("W", v, -1.f, 3.f); });
    EXPECT_FLOAT_EQ(v, 3.f);  // hovering after release changes nothing
}

TEST(UiSlider, IntegerSliderRoundsToNearest) {
    Context ui;
    int v = 0;
    Rect r;
    frame(ui, [&] { ui.slider_int("Index", v, 0, 10); r = ui.last_rect(); });
    const int mx = r.x + int(std::lround(0.62 * (r.w - 1)));
    ui.input_mouse_move(mx, r.y + 1);
    ui.input_mouse_button(true);
    frame(ui, [&] { ui.slider_int("Index", v, 0, 10); });
    EXPECT_EQ(v, int(std::lround(10.0 * (mx - r.x) / (r.w - 1))));
    EXPECT_TRUE(v == 6 || v == 7);
}

TEST(UiTextField, EditsAtTheCaretAndSubmits) {
    Context ui;
    std::string note = "ab";
    Rect r;
    frame(ui, [&] { ui.text_field("note", note); r = ui.last_rect(); });
    EXPECT_FALSE(ui.text_focused());
    ui.input_text("zz");  // not focused: ignored
    frame(ui, [&] { ui.text_field("note", note); });
    EXPECT_EQ(note, "ab");

    ui.input_mouse_move(r.x + 3, r.y + 3);
    ui.input_mouse_button(true);
    frame(ui, [&] { ui.text_field("note", note); });
    ui.input_mouse_button(false);
    EXPECT_TRUE(ui.text_focused());
    ui.input_text("cd\xc3\xa9");  // non-ASCII bytes dropped
    int res = 0;
    frame(ui, [&] { res = ui.text_field("note", note); });
    EXPECT_EQ(note, "abcd");
    EXPECT_TRUE(res & kChanged);

    ui.input_key(Key::Backspace);
    ui.input_key(Key::Left);
    ui.input_key(Key::Left);
    frame(ui, [&] { ui.text_field("note", note); });
    EXPECT_EQ(note, "abc");
    ui.input_text("X");
    frame(ui, [&] { ui.text_field("note", note); });
    EXPECT_EQ(note, "aXbc");
    ui.input_key(Key::Home);
    ui.input_key(Key::Delete);
    frame(ui, [&] { ui.text_field("note", note); });
    EXPECT_EQ(note, "Xbc");
    // While typing, shortcuts are eaten.
    ui.input_key(Key::M);
    frame(ui, [&] {
        EXPECT_FALSE(ui.key_pressed(Key::M));
        ui.text_field("note", note);
    });
    ui.input_key(Key::Enter);
    frame(ui, [&] { res = ui.text_field("note", note); });
    EXPECT_TRUE(res & kSubmitted);
    EXPECT_FALSE(ui.text_focused());
    ui.input_text("q");
    ui.input_key(Key::M);
    frame(ui, [&] {
        EXPECT_TRUE(ui.key_pressed(Key::M));
        ui.text_field("note", note);
    });
    EXPECT_EQ(note, "Xbc");
}

TEST(UiTextField, RespectsMaximumLength) {
    Context ui;
    std::string s;
    Rect r;
    frame(ui, [&] { ui.text_field("t", s, 5); r = ui.last_rect(); });
    ui.input_mouse_move(r.x + 1, r.y + 1);
    ui.input_mouse_button(true);
    ui.input_mouse_button(false);
    frame(ui, [&] { ui.text_field("t", s, 5); });
    ui.input_text("123456789");
    frame(ui, [&] { ui.text_field("t", s, 5); });
    EXPECT_EQ(s, "12345");
}

TEST(UiPlot, ClickAndDragReturnTheDataX) {
    Context ui;
    const double xs[3] = {0, 90, 180}, ys[3] = {1, NAN, 3};
    PlotSpec spec;
    spec.x_min = 0;
    spec.x_max = 180;
    spec.y_min = 0;
    spec.y_max = 4;
    spec.series.push_back(PlotSeries{xs, ys, 3, Color{255, 0, 0, 255}, false});
    spec.series.push_back(PlotSeries{xs, ys, 3, Color{0, 255, 0, 255}, true});
    std::optional<double> got;
    Rect area;
    frame(ui, [&] { got = ui.plot("traj", spec, 120); area = ui.last_plot_area(); });
    EXPECT_FALSE(got);
    ASSERT_GT(area.w, 10);
    // The NaN point breaks the line: no line command; two markers for the finite points.
    int lines = 0, green = 0;
    for (const Command& c : ui.commands().commands) {
        if (c.type == CommandType::Line && c.color == (Color{255, 0, 0, 255})) ++lines;
        if (c.type == CommandType::Rect && c.color == (Color{0, 255, 0, 255})) ++green;
    }
    EXPECT_EQ(lines, 0);
    EXPECT_EQ(green, 2);

    ui.input_mouse_move(area.x + (area.w - 1) / 2, area.y + 5);
    ui.input_mouse_button(true);
    frame(ui, [&] { got = ui.plot("traj", spec, 120); });
    ASSERT_TRUE(got);
    const double want = 180.0 * double((area.w - 1) / 2) / double(area.w - 1);
    if (!(std::fabs(*got - want) < 1e-9)) ADD_FAILURE() << *got << " vs " << want;
    ui.input_mouse_move(area.x + area.w - 1, area.y - 40);  // dragging outside keeps scrubbing
    frame(ui, [&] { got = ui.plot("traj", spec, 120); });
    ASSERT_TRUE(got);
    EXPECT_DOUBLE_EQ(*got, 180.0);
    ui.input_mouse_button(false);
    frame(ui, [&] { got = ui.plot("traj", spec, 120); });
    EXPECT_FALSE(got);
}

TEST(UiTooltip, DrawnLastOnlyWhenHovered) {
    Context ui;
    Rect r;
    frame(ui, [&] { ui.button("B"); ui.tooltip("explains B"); r = ui.last_rect(); });
    for (const Command& c : ui.commands().commands) {
        if (c.type == CommandType::Text) {
            EXPECT_NE(ui.commands().text_of(c), "explains B");
        }
    }
    ui.input_mouse_move(r.x + 1, r.y + 1);
    frame(ui, [&] { ui.button("B"); ui.tooltip("explains B"); });
    const Command& last = ui.commands().commands.back();
    ASSERT_EQ(last.type, CommandType::Text);
    EXPECT_EQ(ui.commands().text_of(last), "explains B");
}

TEST(UiScale, HiDpiScaleMultipliesTextAndRows) {
    Context ui;
    ui.set_scale(2);
    Rect r;
    frame(ui, [&] { ui.label("abc"); r = ui.last_rect(); });
    EXPECT_EQ(r.h, ui.style().row_height * 2);
    const Command* text = nullptr;
    for (const Command& c : ui.commands().commands)
        if (c.type == CommandType::Text) text = &c;
    ASSERT_TRUE(text);
    EXPECT_EQ(text->scale, 2);
    EXPECT_EQ(text->rect.w, 3 * kGlyphW * 2);
}

}  // namespace
}  // namespace lt::ui
