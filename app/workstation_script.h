// `lungtrack view --script FILE`: replays input without a person, one frame at a time.
// One command per line ('#' starts a comment); coordinates are window coordinates:
//   key NAME            LEFT RIGHT UP DOWN PAGEUP PAGEDOWN HOME END SPACE ENTER ESCAPE
//                       BACKSPACE DELETE TAB, or a letter A..Z    (one frame)
//   click X Y           press, next frame release        (two frames)
//   drag X0 Y0 X1 Y1    press at 0, move to 1, release   (three frames)
//   move X Y            (one frame)
//   type TEXT           the rest of the line as typed characters (one frame)
//   wait_frames N       N frames without input
//   screenshot PATH     saves the next frame as PNG (one frame)
//   wait_tracking       frames until the background tracker is idle
//   quit                ends the view after this frame (also implied at the end)
#pragma once
#include <string>
#include <vector>

#include "app/ui/ui.h"

namespace lt {

struct ScriptStep {
    enum class Kind { Key, Click, Drag, Move, Type, Wait, WaitTracking, Screenshot, Quit } kind = Kind::Wait;
    ui::Key key = ui::Key::Space;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int frames = 1;
    std::string text;  // Type: characters; Screenshot: path
    int line = 0;
};

// InputError naming the file and line for anything it does not understand.
std::vector<ScriptStep> parse_script(const std::string& text, const std::string& path_for_errors);
std::vector<ScriptStep> read_script(const std::string& path);

class ScriptPlayer {
public:
    explicit ScriptPlayer(std::vector<ScriptStep> steps) : steps_(std::move(steps)) {}

    struct FrameActions {
        std::string screenshot;  // save this frame here (after drawing) when not empty
        bool quit = false;       // close after this frame
    };
    // Feeds this frame's events to `ui` (before begin_frame). pixel_ratio: framebuffer pixels per
    // window unit. tracking_busy: a background tracker is still running (for wait_tracking).
    FrameActions feed(ui::Context& ui, double pixel_ratio, bool tracking_busy = false);
    bool finished() const { return next_ >= steps_.size(); }

private:
    std::vector<ScriptStep> steps_;
    std::size_t next_ = 0;
    int phase_ = 0;  // frames already spent on steps_[next_]
};

}  // namespace lt
