// The in-house immediate-mode UI core (microui's architecture, written here, no GL inside).
// Each frame: feed input, begin_frame, call widgets (each one a function that draws into the
// command list and returns what happened), end_frame, hand commands() to a backend.
// IDs are FNV-1a hashes over an ID stack (push_id/pop_id), so widgets in loops stay distinct.
// Hot = under the mouse; active = being pressed/dragged/edited. All sizes are framebuffer
// pixels; `scale` (integer, HiDPI) multiplies the font and the paddings.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "app/ui/commands.h"
#include "app/ui/ui_types.h"

namespace lt::ui {

using Id = std::uint32_t;

inline constexpr std::uint32_t kFnvOffset = 2166136261u;
inline constexpr std::uint32_t kFnvPrime = 16777619u;
// FNV-1a of `n` bytes, continuing from `seed`.
inline std::uint32_t fnv1a(const void* data, std::size_t n, std::uint32_t seed = kFnvOffset) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) seed = (seed ^ p[i]) * kFnvPrime;
    return seed;
}

// Keys as the keyboard has them (named keys, then the letters A..Z as key codes); what a key
// means is the application's business (the workstation maps keys to its actions).
enum class Key : std::uint8_t {
    Left, Right, Up, Down, PageUp, PageDown, Home, End, Space, Enter, Escape, Backspace, Delete, Tab,
    A, B, C, D, E, F, G, H, I, J, K, L, M, N, O, P, Q, R, S, T, U, V, W, X, Y, Z,
    Count
};
// The key of letter 'a'..'z' or 'A'..'Z' (nullopt for anything else).
inline std::optional<Key> letter_key(char c) {
    if (c >= 'a' && c <= 'z') c = char(c - 'a' + 'A');
    if (c < 'A' || c > 'Z') return std::nullopt;
    return Key(int(Key::A) + (c - 'A'));
}

enum Result : int { kNone = 0, kChanged = 1, kSubmitted = 2 };

struct Style {
    Color text{230, 232, 235, 255};
    Color text_dim{150, 156, 165, 255};
    Color panel{28, 31, 36, 235};
    Color base{48, 53, 61, 255};       // widget background
    Color base_hot{64, 71, 82, 255};
    Color base_active{80, 90, 104, 255};
    Color accent{70, 150, 255, 255};
    Color border{90, 98, 110, 255};
    Color tooltip{12, 12, 14, 240};
    int padding = 4;     // at scale 1
    int spacing = 4;
    int row_height = 22;
};

struct PlotSeries {
    const double* x = nullptr;
    const double* y = nullptr;
    std::size_t count = 0;
    Color color;
    bool markers = false;  // false: a line through finite points; true: a small square per point
    int marker_px = 3;     // at scale 1
    const std::uint8_t* breaks = nullptr;  // optional, count entries: 1 = do not join point i to i - 1
};

struct PlotSpec {
    double x_min = 0, x_max = 1, y_min = 0, y_max = 1;  // x_min is the left end: x_min > x_max runs right to left
    std::vector<PlotSeries> series;
    std::optional<double> cursor_x;  // vertical line (the current projection)
    std::string title;               // drawn in the top-left corner
    std::string x_label, y_label;
};

struct ContextConfig {
    std::size_t max_commands = 16384;
    std::size_t max_text_bytes = 1 << 16;
    int scale = 1;
};

class Context {
public:
    explicit Context(const ContextConfig& cfg = {});

    // ---- input, fed between frames (applies to the next begin_frame) ----
    void input_mouse_move(int x, int y);
    void input_mouse_button(bool down);  // left button
    void input_scroll(int dy);
    void input_key(Key k);               // one press (auto-repeat presses call it again)
    void input_text(std::string_view utf8);  // printable ASCII is kept, the rest dropped

    // ---- frame ----
    void begin_frame(int width_px, int height_px);
    void end_frame();
    const CommandList& commands() const { return cmds_; }
    int scale() const { return scale_; }
    void set_scale(int s) { scale_ = s < 1 ? 1 : s; }
    Style& style() { return style_; }
    int width() const { return width_; }
    int height() const { return height_; }

    // ---- IDs ----
    Id get_id(std::string_view name) const;
    Id get_id(int index) const;
    void push_id(std::string_view name);
    void push_id(int index);
    void pop_id();
    std::size_t id_depth() const { return id_stack_.size(); }

    // ---- queries the app uses for its own shortcuts ----
    bool key_pressed(Key k) const;        // pressed this frame and not eaten by a focused text field
    bool mouse_pressed() const { return mouse_pressed_; }
    bool mouse_down() const { return mouse_down_; }
    int mouse_x() const { return mouse_x_; }
    int mouse_y() const { return mouse_y_; }
    int scroll() const { return scroll_; }
    bool text_focused() const { return focus_ != 0; }
    bool mouse_over_ui() const { return mouse_over_panel_; }  // the last frame's panels contained the mouse
    Id hot() const { return hot_; }
    Id active() const { return active_; }

    // ---- layout: a panel area, split into rows of columns ----
    void begin_panel(Rect area, bool background = true);
    void end_panel();
    // Next rows have these column widths (pixels at scale 1; <= 0: share what is left) and height
    // (pixels at scale 1; 0: the style's row height).
    void layout_row(std::initializer_list<int> widths, int height = 0);
    Rect layout_next();
    void layout_space(int height);  // vertical gap (scale 1 pixels)

    // ---- widgets (rect from layout_next) ----
    bool button(std::string_view label);                        // true on press+release inside
    bool toggle(std::string_view label, bool& value, std::optional<Color> text_color = std::nullopt);  // true when flipped
    bool slider(std::string_view label, float& value, float lo, float hi, const char* fmt = "%.2f");
    bool slider_int(std::string_view label, int& value, int lo, int hi);
    void label(std::string_view text, std::optional<Color> color = std::nullopt);
    // Clicking or dragging inside returns the x under the mouse (a scrubber).
    std::optional<double> plot(std::string_view name, const PlotSpec& spec, int height = 160);
    int text_field(std::string_view name, std::string& text, std::size_t max_length = 200);
    // Shows `text` near the mouse if the last widget is hovered (drawn on top at end_frame).
    void tooltip(std::string_view text);
    Rect last_rect() const { return last_rect_; }
    Rect last_plot_area() const { return last_plot_area_; }  // data area of the last plot()

    // ---- raw drawing for app overlays (clipped by the current clip) ----
    void draw_rect(Rect r, Color c);
    void draw_box(Rect r, Color c, int thickness = 1);
    void draw_line(int x0, int y0, int x1, int y1, Color c, int thickness = 1);
    void draw_text(int x, int y, std::string_view text, Color c);
    void draw_image(Rect r, int texture_id, float level, float window, Colormap map = Colormap::Grey,
                    std::uint8_t alpha = 255, float u0 = 0.f, float v0 = 0.f, float u1 = 1.f, float v1 = 1.f);
    void push_clip(Rect r);
    void pop_clip();
    Rect clip() const;

private:
    bool update_control(Id id, Rect r);  // hot/active bookkeeping; true when hovered
    template <class T>
    bool slider_impl(std::string_view label, T& value, T lo, T hi, const char* fmt);
    bool mouse_released_inside(Id id, Rect r) const;
    void set_clip_command(Rect r);

    CommandList cmds_;
    Style style_;
    int scale_ = 1;
    int width_ = 0, height_ = 0;

    std::vector<Id> id_stack_;
    std::vector<Rect> clip_stack_;

    // input: pending (fed) and current frame
    int in_mouse_x_ = 0, in_mouse_y_ = 0, in_scroll_ = 0;
    bool in_mouse_down_ = false, in_pressed_ = false, in_released_ = false;
    std::vector<Key> in_keys_;
    std::string in_text_;

    int mouse_x_ = 0, mouse_y_ = 0, scroll_ = 0;
    bool mouse_down_ = false, mouse_pressed_ = false, mouse_released_ = false;
    std::vector<Key> keys_;
    std::string text_;

    Id hot_ = 0, active_ = 0, focus_ = 0, last_id_ = 0;
    Id next_hot_ = 0;
    bool focus_touched_ = false;
    std::size_t cursor_ = 0;  // text field caret (bytes)
    Rect last_rect_;
    Rect last_plot_area_;
    bool last_hovered_ = false;

    // layout
    Rect panel_;
    std::vector<int> row_widths_;
    int row_height_ = 0, row_index_ = 0, cursor_x_ = 0, cursor_y_ = 0, row_y_ = 0;
    bool in_panel_ = false;
    bool mouse_over_panel_ = false, next_mouse_over_panel_ = false;

    std::string tooltip_text_;
    int tooltip_x_ = 0, tooltip_y_ = 0;
};

}  // namespace lt::ui
