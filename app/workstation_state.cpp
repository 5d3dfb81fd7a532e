#include "app/workstation_state.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/projection_io.h"

namespace lt {

void PlaybackClock::toggle(double now_s, std::size_t& frame, std::size_t last) {
    playing_ = !playing_;
    if (playing_ && frame == last) frame = 0;
    accumulated_s_ = 0.0;
    last_now_s_ = now_s;  // time before the press does not count as play
}

void PlaybackClock::tick(double now_s, double dt, std::size_t& frame, std::size_t last) {
    if (playing_) {
        accumulated_s_ += std::max(0.0, now_s - last_now_s_);
        while (accumulated_s_ >= dt && playing_) {
            accumulated_s_ -= dt;
            if (frame < last) ++frame;
            if (frame == last) playing_ = false;
        }
    }
    last_now_s_ = now_s;
}

WindowLevel fit_window_level(const ImageF& img) {
    WindowLevel wl;
    auto_window_level(img, wl.level, wl.window);
    if (!(wl.window > 0)) wl.window = 1.f;
    return wl;
}

WindowLevel fit_ncc_range(const ImageF& map) {
    float lo = 1.f, hi = -1.f;  // NCC lies in [-1, 1]: any value replaces these
    for (float v : map.px)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!(hi > lo)) lo = -1.f, hi = 1.f;
    return WindowLevel{0.5f * (lo + hi), hi - lo};
}

void ProjectionDisplay::fit_to(const ImageF& img) {
    fit = fit_window_level(img);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (float v : img.px)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    min = std::isfinite(lo) ? lo : 0.f;
    max = std::isfinite(hi) && hi > lo ? hi : min + 1.f;
}

const std::vector<Shortcut>& workstation_shortcuts() {
    using K = Action::Kind;
    static const std::vector<Shortcut> keys = {
        {ui::Key::Right, {K::Step, +1}},    {ui::Key::Left, {K::Step, -1}},   {ui::Key::PageDown, {K::Step, +10}},
        {ui::Key::PageUp, {K::Step, -10}},  {ui::Key::Home, {K::First, 0}},   {ui::Key::End, {K::Last, 0}},
        {ui::Key::M, {K::ToggleMiss, 0}},   {ui::Key::E, {K::Export, 0}},     {ui::Key::R, {K::Rerun, 0}},
        {ui::Key::Space, {K::TogglePlay, 0}}};
    return keys;
}

}  // namespace lt
