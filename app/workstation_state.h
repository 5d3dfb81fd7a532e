// Small value types of the workstation: the playback clock, window/level fits, and the one
// action type that keys and buttons both produce (Workstation::apply carries it out).
#pragma once
#include <cstddef>
#include <vector>

#include "app/ui/ui.h"
#include "core/image.h"

namespace lt {

// Plays the projections at the acquisition's frame rate from a caller-given clock (a real one
// in the window, a virtual one in scripts and tests).
class PlaybackClock {
public:
    bool playing() const { return playing_; }
    // Play/pause at now_s; playing from the last frame starts again at the first.
    void toggle(double now_s, std::size_t& frame, std::size_t last);
    // Advances `frame` by the frame intervals elapsed since the last tick (time before a
    // toggle does not count) and stops at `last`. Call once per UI frame.
    void tick(double now_s, double frame_interval_s, std::size_t& frame, std::size_t last);

private:
    bool playing_ = false;
    double accumulated_s_ = 0.0, last_now_s_ = 0.0;
};

struct WindowLevel {
    float level = 0.f, window = 1.f;
};
// The projection's automatic window/level (io/projection_io's), window 1 when degenerate.
WindowLevel fit_window_level(const ImageF& img);
// An NCC map's heat scale: the map's own finite range, so the peak's shape shows ([-1, 1]
// when the map is flat or empty).
WindowLevel fit_ncc_range(const ImageF& map);

// How the projection is shown: the window/level in use, the automatic one, and the finite
// value range the sliders span.
struct ProjectionDisplay {
    WindowLevel shown, fit;
    float min = 0.f, max = 1.f;
    void fit_to(const ImageF& img);  // fit, min and max from img (shown is left alone)
};

// Window/level of the tracker's images of the current projection.
struct TrackImageFits {
    WindowLevel drr{0.f, 1.f}, intensified{0.f, 1.f}, ncc_first{0.5f, 1.f}, ncc_second{0.5f, 1.f};
};

// What a key or a button asks the workstation to do.
struct Action {
    enum class Kind { Step, First, Last, Select, TogglePlay, ToggleMiss, PrevMiss, NextMiss, PrevUnsure, NextUnsure, Export, Rerun };
    Kind kind = Kind::Step;
    long amount = 0;  // Step: projections (negative: back); Select: the row
};

// The workstation's keyboard shortcuts, in the order they are applied within a frame.
struct Shortcut {
    ui::Key key;
    Action action;
};
const std::vector<Shortcut>& workstation_shortcuts();

}  // namespace lt
