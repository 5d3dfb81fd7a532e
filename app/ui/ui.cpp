#include "app/ui/ui.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "app/ui/font.h"

namespace lt::ui {

namespace {
constexpr Rect kUnclipped{-(1 << 20), -(1 << 20), 1 << 21, 1 << 21};

// Characters of `s` that fit in `width_px` at `scale` (monospace font).
std::string_view fit_text(std::string_view s, int width_px, int scale) {
    const int n = std::max(0, width_px / (kGlyphW * scale));
    return s.substr(0, std::min<std::size_t>(s.size(), std::size_t(n)));
}

// A plot's data area mapping: data (x, y) to framebuffer pixels.
struct PlotMap {
    const PlotSpec& spec;
    Rect inner;
    int px(double x) const {
        return inner.x + int(std::lround((x - spec.x_min) / (spec.x_max - spec.x_min) * double(inner.w - 1)));
    }
    int py(double y) const {
        return inner.y + inner.h - 1 - int(std::lround((y - spec.y_min) / (spec.y_max - spec.y_min) * double(inner.h - 1)));
    }
};

// Tick labels at the extremes (inside the data area's height, so they never meet the title)
// and the x axis label.
void draw_plot_ticks(Context& ui, const PlotSpec& spec, Rect inner) {
    const int s = ui.scale(), lh = line_height_px(s);
    const Color dim = ui.style().text_dim;
    auto tick = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.0f", v);
        return std::string(buf);
    };
    if (spec.y_max - spec.y_min > 0) {
        const std::string top = tick(spec.y_max), bottom = tick(spec.y_min);
        ui.draw_text(inner.x - text_width_px(top, s) - 3 * s, inner.y, top, dim);
        ui.draw_text(inner.x - text_width_px(bottom, s) - 3 * s, inner.y + inner.h - lh, bottom, dim);
    }
    if (spec.x_max != spec.x_min) {  // x_min is the left end, also when it is the larger (a scan running down)
        const std::string a = tick(spec.x_min), b = tick(spec.x_max);
        ui.draw_text(inner.x, inner.y + inner.h + 2 * s, a, dim);
        ui.draw_text(inner.x + inner.w - text_width_px(b, s), inner.y + inner.h + 2 * s, b, dim);
        if (!spec.x_label.empty()) {
            const int w = text_width_px(spec.x_label, s);
            ui.draw_text(inner.x + (inner.w - w) / 2, inner.y + inner.h + 2 * s, spec.x_label, dim);
        }
    }
}

// The series (lines with gaps at non-finite points, or markers) and the cursor, clipped.
void draw_plot_data(Context& ui, const PlotSpec& spec, Rect inner) {
    const int s = ui.scale();
    const PlotMap map{spec, inner};
    ui.push_clip(inner);
    for (const PlotSeries& ser : spec.series) {
        if (!ser.x || !ser.y) continue;
        bool have_prev = false;
        int px0 = 0, py0 = 0;
        for (std::size_t i = 0; i < ser.count; ++i) {
            const double x = ser.x[i], y = ser.y[i];
            if (ser.breaks && ser.breaks[i]) have_prev = false;  // not neighbouring frames
            if (!std::isfinite(x) || !std::isfinite(y)) {
                have_prev = false;  // a gap, not a line through missing data
                continue;
            }
            const int px = map.px(x), py = map.py(y);
            if (ser.markers) {
                const int m = ser.marker_px * s;
                ui.draw_rect(Rect{px - m / 2, py - m / 2, m, m}, ser.color);
            } else if (have_prev && (px != px0 || py != py0)) {
                ui.draw_line(px0, py0, px, py, ser.color, s);
            }
            if (!ser.markers && (!have_prev || px != px0 || py != py0)) px0 = px, py0 = py;
            have_prev = true;
        }
    }
    if (spec.cursor_x) {
        const int cx = map.px(*spec.cursor_x);
        ui.draw_rect(Rect{cx, inner.y, s, inner.h}, Color{255, 255, 255, 200});
    }
    ui.pop_clip();
}

}  // namespace

Context::Context(const ContextConfig& cfg) : cmds_(cfg.max_commands, cfg.max_text_bytes), scale_(std::max(1, cfg.scale)) {}

// ---------------------------------------------------------------- input

void Context::input_mouse_move(int x, int y) {
    in_mouse_x_ = x;
    in_mouse_y_ = y;
}

void Context::input_mouse_button(bool down) {
    if (down && !in_mouse_down_) in_pressed_ = true;
    if (!down && in_mouse_down_) in_released_ = true;
    in_mouse_down_ = down;
}

void Context::input_scroll(int dy) { in_scroll_ += dy; }
void Context::input_key(Key k) { in_keys_.push_back(k); }

void Context::input_text(std::string_view utf8) {
    for (char c : utf8)
        if (c >= 32 && c <= 126) in_text_.push_back(c);
}

// ---------------------------------------------------------------- frame

void Context::begin_frame(int width_px, int height_px) {
    width_ = width_px;
    height_ = height_px;
    cmds_.clear();
    id_stack_.clear();
    clip_stack_.clear();

    mouse_x_ = in_mouse_x_;
    mouse_y_ = in_mouse_y_;
    mouse_down_ = in_mouse_down_;
    mouse_pressed_ = in_pressed_;
    // A press and release fed within one frame still counts as a click.
    mouse_released_ = in_released_;
    scroll_ = in_scroll_;
    keys_.swap(in_keys_);
    in_keys_.clear();
    text_.swap(in_text_);
    in_text_.clear();
    in_pressed_ = in_released_ = false;
    in_scroll_ = 0;

    hot_ = 0;
    last_id_ = 0;
    last_hovered_ = false;
    focus_touched_ = false;
    tooltip_text_.clear();
    mouse_over_panel_ = next_mouse_over_panel_;
    next_mouse_over_panel_ = false;

    panel_ = Rect{0, 0, width_, height_};
    in_panel_ = false;
    cursor_y_ = 0;
    row_widths_ = {0};
    row_height_ = 0;
    row_index_ = 1;  // forces a new row on the first layout_next
}

void Context::end_frame() {
    if (!tooltip_text_.empty()) {
        set_clip_command(kUnclipped);
        clip_stack_.clear();
        const int s = scale_, pad = style_.padding * s;
        const int w = text_width_px(tooltip_text_, s) + 2 * pad, h = text_height_px(tooltip_text_, s) + 2 * pad;
        int x = tooltip_x_, y = tooltip_y_;
        if (x + w > width_) x = std::max(0, width_ - w);
        if (y + h > height_) y = std::max(0, tooltip_y_ - h - 20 * s);
        draw_rect(Rect{x, y, w, h}, style_.tooltip);
        draw_box(Rect{x, y, w, h}, style_.border, s);
        draw_text(x + pad, y + pad, tooltip_text_, style_.text);
    }
    if (!mouse_down_) active_ = 0;
    // Pressing anywhere outside the focused text field ends editing.
    if (mouse_pressed_ && !focus_touched_) focus_ = 0;
}

// ---------------------------------------------------------------- IDs

Id Context::get_id(std::string_view name) const {
    const Id seed = id_stack_.empty() ? kFnvOffset : id_stack_.back();
    return fnv1a(name.data(), name.size(), seed);
}

Id Context::get_id(int index) const {
    const Id seed = id_stack_.empty() ? kFnvOffset : id_stack_.back();
    return fnv1a(&index, sizeof index, seed);
}

void Context::push_id(std::string_view name) { id_stack_.push_back(get_id(name)); }
void Context::push_id(int index) { id_stack_.push_back(get_id(index)); }
void Context::pop_id() {
    if (!id_stack_.empty()) id_stack_.pop_back();
}

bool Context::key_pressed(Key k) const {
    if (focus_ != 0) return false;  // typing into a note must not scrub or mark
    return std::find(keys_.begin(), keys_.end(), k) != keys_.end();
}

// ---------------------------------------------------------------- hot / active

bool Context::update_control(Id id, Rect r) {
    const bool over = r.contains(mouse_x_, mouse_y_) && clip().contains(mouse_x_, mouse_y_);
    last_id_ = id;
    last_rect_ = r;
    last_hovered_ = over;
    if (over && (active_ == 0 || active_ == id)) hot_ = id;
    if (mouse_pressed_ && over && active_ == 0) active_ = id;
    return over;
}

bool Context::mouse_released_inside(Id id, Rect r) const {
    return mouse_released_ && active_ == id && r.contains(mouse_x_, mouse_y_);
}

// ---------------------------------------------------------------- layout

void Context::begin_panel(Rect area, bool background) {
    panel_ = area;
    in_panel_ = true;
    if (area.contains(mouse_x_, mouse_y_)) next_mouse_over_panel_ = true;
    if (background) draw_rect(area, style_.panel);
    push_clip(area);
    cursor_y_ = area.y + style_.padding * scale_;
    row_widths_ = {0};
    row_height_ = 0;
    row_index_ = 1;
}

void Context::end_panel() {
    pop_clip();
    in_panel_ = false;
    panel_ = Rect{0, 0, width_, height_};
}

void Context::layout_row(std::initializer_list<int> widths, int height) {
    row_widths_.assign(widths.begin(), widths.end());
    if (row_widths_.empty()) row_widths_ = {0};
    row_height_ = height;
    row_index_ = int(row_widths_.size());  // next layout_next starts a fresh row
}

void Context::layout_space(int height) { cursor_y_ += height * scale_; }

Rect Context::layout_next() {
    const int s = scale_, pad = style_.padding * s, gap = style_.spacing * s;
    const int h = (row_height_ > 0 ? row_height_ : style_.row_height) * s;
    if (row_index_ >= int(row_widths_.size())) {
        row_index_ = 0;
        row_y_ = cursor_y_;
        cursor_y_ += h + gap;
        cursor_x_ = panel_.x + pad;
    }
    const int avail = panel_.w - 2 * pad - gap * (int(row_widths_.size()) - 1);
    int fixed = 0, fills = 0;
    for (int w : row_widths_) (w > 0 ? fixed += w * s : ++fills);
    const int fill_w = fills ? std::max(0, (avail - fixed) / fills) : 0;
    const int w = row_widths_[std::size_t(row_index_)] > 0 ? row_widths_[std::size_t(row_index_)] * s : fill_w;
    Rect r{cursor_x_, row_y_, w, h};
    cursor_x_ += w + gap;
    ++row_index_;
    return r;
}

// ---------------------------------------------------------------- drawing

Rect Context::clip() const { return clip_stack_.empty() ? kUnclipped : clip_stack_.back(); }

void Context::set_clip_command(Rect r) {
    Command c;
    c.type = CommandType::Clip;
    c.rect = r;
    cmds_.push(c);
}

void Context::push_clip(Rect r) {
    const Rect c = clip().intersect(r);
    clip_stack_.push_back(c);
    set_clip_command(c);
}

void Context::pop_clip() {
    if (!clip_stack_.empty()) clip_stack_.pop_back();
    set_clip_command(clip());
}

void Context::draw_rect(Rect r, Color col) {
    if (r.empty() || clip().intersect(r).empty()) return;
    Command c;
    c.type = CommandType::Rect;
    c.rect = r;
    c.color = col;
    cmds_.push(c);
}

void Context::draw_box(Rect r, Color col, int t) {
    t = std::max(1, t);
    draw_rect(Rect{r.x, r.y, r.w, t}, col);
    draw_rect(Rect{r.x, r.y + r.h - t, r.w, t}, col);
    draw_rect(Rect{r.x, r.y + t, t, r.h - 2 * t}, col);
    draw_rect(Rect{r.x + r.w - t, r.y + t, t, r.h - 2 * t}, col);
}

void Context::draw_line(int x0, int y0, int x1, int y1, Color col, int thickness) {
    const Rect bounds{std::min(x0, x1) - thickness, std::min(y0, y1) - thickness, std::abs(x1 - x0) + 2 * thickness + 1,
                      std::abs(y1 - y0) + 2 * thickness + 1};
    if (clip().intersect(bounds).empty()) return;
    Command c;
    c.type = CommandType::Line;
    c.x0 = x0, c.y0 = y0, c.x1 = x1, c.y1 = y1;
    c.thickness = std::max(1, thickness);
    c.color = col;
    cmds_.push(c);
}

void Context::draw_text(int x, int y, std::string_view text, Color col) {
    if (text.empty()) return;
    const Rect r{x, y, text_width_px(text, scale_), text_height_px(text, scale_)};
    if (clip().intersect(r).empty()) return;
    Command c;
    c.type = CommandType::Text;
    c.rect = r;
    c.color = col;
    c.scale = scale_;
    cmds_.push_text(c, text);
}

void Context::draw_image(Rect r, int texture_id, float level, float window, Colormap map, std::uint8_t alpha, float u0,
                         float v0, float u1, float v1) {
    if (r.empty() || clip().intersect(r).empty()) return;
    Command c;
    c.type = CommandType::Image;
    c.rect = r;
    c.texture_id = texture_id;
    c.level = level;
    c.window = window;
    c.colormap = map;
    c.color = Color{255, 255, 255, alpha};
    c.u0 = u0, c.v0 = v0, c.u1 = u1, c.v1 = v1;
    cmds_.push(c);
}

// ---------------------------------------------------------------- widgets

bool Context::button(std::string_view label) {
    const Id id = get_id(label);
    const Rect r = layout_next();
    update_control(id, r);
    const bool clicked = mouse_released_inside(id, r);
    const Color bg = active_ == id ? style_.base_active : hot_ == id ? style_.base_hot : style_.base;
    draw_rect(r, bg);
    const std::string_view t = fit_text(label, r.w - 2 * style_.padding * scale_, scale_);
    draw_text(r.x + (r.w - text_width_px(t, scale_)) / 2, r.y + (r.h - line_height_px(scale_)) / 2, t, style_.text);
    return clicked;
}

bool Context::toggle(std::string_view label, bool& value, std::optional<Color> text_color) {
    const Id id = get_id(label);
    const Rect r = layout_next();
    update_control(id, r);
    const bool clicked = mouse_released_inside(id, r);
    if (clicked) value = !value;
    const int s = scale_, box = std::min(r.h, 14 * s);
    const Rect b{r.x, r.y + (r.h - box) / 2, box, box};
    draw_rect(b, hot_ == id ? style_.base_hot : style_.base);
    draw_box(b, style_.border, s);
    if (value) draw_rect(Rect{b.x + 3 * s, b.y + 3 * s, b.w - 6 * s, b.h - 6 * s}, style_.accent);
    const int tx = b.x + box + style_.padding * s;
    draw_text(tx, r.y + (r.h - line_height_px(s)) / 2, fit_text(label, r.x + r.w - tx, s), text_color.value_or(style_.text));
    return clicked;
}

// The one slider for both value types: drag to a fraction of the track, clamp, draw the fill,
// the thumb and "label: value". Integers map the fraction in double and round; floats stay float.
template <class T>
bool Context::slider_impl(std::string_view label, T& value, T lo, T hi, const char* fmt) {
    using Frac = std::conditional_t<std::is_integral_v<T>, double, float>;
    const Id id = get_id(label);
    const Rect r = layout_next();
    update_control(id, r);
    const T before = value;
    if (active_ == id && mouse_down_ && r.w > 1 && hi > lo) {
        const Frac t = std::clamp(Frac(mouse_x_ - r.x) / Frac(r.w - 1), Frac(0), Frac(1));
        if constexpr (std::is_integral_v<T>) value = lo + T(std::lround(t * Frac(hi - lo)));
        else value = lo + t * (hi - lo);
    }
    if constexpr (std::is_integral_v<T>) {
        value = std::clamp(value, lo, std::max(lo, hi));
    } else {
        if (!(value >= lo)) value = lo;  // NaN-safe clamp
        if (value > hi) value = hi;
    }
    draw_rect(r, active_ == id ? style_.base_active : hot_ == id ? style_.base_hot : style_.base);
    const Frac t = hi > lo ? Frac(value - lo) / Frac(hi - lo) : Frac(0);
    const int s = scale_, thumb = 6 * s;
    const int tx = r.x + int(std::lround(t * Frac(r.w - thumb)));
    draw_rect(Rect{r.x, r.y, tx - r.x + thumb / 2, r.h}, Color{style_.accent.r, style_.accent.g, style_.accent.b, 90});
    draw_rect(Rect{tx, r.y, thumb, r.h}, style_.accent);
    char num[64];
    std::snprintf(num, sizeof num, fmt, value);
    std::string text(label);
    text += ": ";
    text += num;
    const std::string_view shown = fit_text(text, r.w - 2 * style_.padding * s, s);
    draw_text(r.x + (r.w - text_width_px(shown, s)) / 2, r.y + (r.h - line_height_px(s)) / 2, shown, style_.text);
    return value != before;
}

bool Context::slider(std::string_view label, float& value, float lo, float hi, const char* fmt) {
    return slider_impl<float>(label, value, lo, hi, fmt);
}

bool Context::slider_int(std::string_view label, int& value, int lo, int hi) {
    return slider_impl<int>(label, value, lo, hi, "%d");
}

void Context::label(std::string_view text, std::optional<Color> color) {
    const Rect r = layout_next();
    last_id_ = 0;
    last_rect_ = r;
    last_hovered_ = r.contains(mouse_x_, mouse_y_);
    draw_text(r.x, r.y + (r.h - line_height_px(scale_)) / 2, fit_text(text, r.w, scale_), color.value_or(style_.text));
}

std::optional<double> Context::plot(std::string_view name, const PlotSpec& spec, int height) {
    const Id id = get_id(name);
    Rect r;
    if (height > 0) {
        const auto saved_w = row_widths_;
        const int saved_h = row_height_;
        row_widths_ = {0};
        row_height_ = height;
        row_index_ = 1;
        r = layout_next();
        row_widths_ = saved_w;
        row_height_ = saved_h;
        row_index_ = int(row_widths_.size());
    } else {
        r = layout_next();
    }
    const int s = scale_, lh = line_height_px(s);
    // Room for y tick labels on the left and x tick labels below.
    const Rect inner{r.x + 7 * kGlyphW * s, r.y + lh + 2 * s, r.w - 7 * kGlyphW * s - 4 * s, r.h - 2 * lh - 4 * s};
    draw_rect(r, style_.base);
    if (!spec.title.empty()) draw_text(r.x + style_.padding * s, r.y + s, fit_text(spec.title, r.w, s), style_.text);
    if (inner.w < 2 || inner.h < 2) return std::nullopt;
    draw_rect(inner, Color{20, 22, 26, 255});
    last_plot_area_ = inner;
    update_control(id, inner);

    const double xr = spec.x_max - spec.x_min, yr = spec.y_max - spec.y_min;
    draw_plot_ticks(*this, spec, inner);

    std::optional<double> clicked;
    if (active_ == id && mouse_down_ && xr != 0) {
        const double t = std::clamp(double(mouse_x_ - inner.x) / double(inner.w - 1), 0.0, 1.0);
        clicked = spec.x_min + t * xr;
    }

    if (xr != 0 && yr > 0) draw_plot_data(*this, spec, inner);
    last_rect_ = r;
    return clicked;
}

int Context::text_field(std::string_view name, std::string& text, std::size_t max_length) {
    const Id id = get_id(name);
    const Rect r = layout_next();
    update_control(id, r);
    int result = kNone;
    if (mouse_pressed_ && r.contains(mouse_x_, mouse_y_) && clip().contains(mouse_x_, mouse_y_)) {
        if (focus_ != id) cursor_ = text.size();
        focus_ = id;
    }
    if (focus_ == id) {
        focus_touched_ = true;
        cursor_ = std::min(cursor_, text.size());
        for (char c : text_) {
            if (text.size() >= max_length) break;
            text.insert(text.begin() + std::ptrdiff_t(cursor_), c);
            ++cursor_;
            result |= kChanged;
        }
        for (Key k : keys_) {
            switch (k) {
            case Key::Backspace:
                if (cursor_ > 0) text.erase(--cursor_, 1), result |= kChanged;
                break;
            case Key::Delete:
                if (cursor_ < text.size()) text.erase(cursor_, 1), result |= kChanged;
                break;
            case Key::Left: cursor_ = cursor_ > 0 ? cursor_ - 1 : 0; break;
            case Key::Right: cursor_ = std::min(text.size(), cursor_ + 1); break;
            case Key::Home: cursor_ = 0; break;
            case Key::End: cursor_ = text.size(); break;
            case Key::Enter: result |= kSubmitted; focus_ = 0; break;
            case Key::Escape: focus_ = 0; break;
            default: break;
            }
        }
    }
    const int s = scale_, pad = style_.padding * s;
    draw_rect(r, focus_ == id ? style_.base_active : hot_ == id ? style_.base_hot : style_.base);
    if (focus_ == id) draw_box(r, style_.accent, s);
    // Show the end of long text so the caret stays visible.
    const int max_chars = std::max(1, (r.w - 2 * pad) / (kGlyphW * s) - 1);
    std::size_t first = 0;
    if (focus_ == id && cursor_ > std::size_t(max_chars)) first = cursor_ - std::size_t(max_chars);
    const std::string_view shown = std::string_view(text).substr(first, std::size_t(max_chars));
    const int ty = r.y + (r.h - line_height_px(s)) / 2;
    draw_text(r.x + pad, ty, shown, style_.text);
    if (focus_ == id)
        draw_rect(Rect{r.x + pad + int(cursor_ - first) * kGlyphW * s, ty + s, s, line_height_px(s) - 2 * s}, style_.text);
    return result;
}

void Context::tooltip(std::string_view text) {
    if (!last_hovered_ || text.empty()) return;
    tooltip_text_ = std::string(text);
    tooltip_x_ = mouse_x_ + 12 * scale_;
    tooltip_y_ = mouse_y_ + 16 * scale_;
}

}  // namespace lt::ui
