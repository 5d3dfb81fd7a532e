#include "app/workstation_script.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/errors.h"
#include "core/printable.h"

namespace lt {

namespace {
const std::map<std::string, ui::Key>& key_names() {
    static const std::map<std::string, ui::Key> names = {
        {"LEFT", ui::Key::Left},   {"RIGHT", ui::Key::Right},         {"UP", ui::Key::Up},
        {"DOWN", ui::Key::Down},   {"PAGEUP", ui::Key::PageUp},       {"PAGEDOWN", ui::Key::PageDown},
        {"HOME", ui::Key::Home},   {"END", ui::Key::End},             {"SPACE", ui::Key::Space},
        {"ENTER", ui::Key::Enter}, {"ESCAPE", ui::Key::Escape},       {"BACKSPACE", ui::Key::Backspace},
        {"DELETE", ui::Key::Delete}, {"TAB", ui::Key::Tab}};
    return names;
}

constexpr int kMaxCoord = 1 << 16;
constexpr int kMaxWait = 1000000;
}  // namespace

std::vector<ScriptStep> parse_script(const std::string& text, const std::string& path) {
    std::vector<ScriptStep> steps;
    std::istringstream in(text);
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const auto first = line.find_first_not_of(" \t");
        if (first == std::string::npos || line[first] == '#') continue;
        std::istringstream ls(line.substr(first));
        std::string cmd;
        ls >> cmd;
        const auto fail = [&](const std::string& why) {
            return InputError(path, "line " + std::to_string(line_no) + ": " + why);
        };
        auto read_ints = [&](int n, int lo, int hi, int* out) {
            for (int i = 0; i < n; ++i) {
                long long v;
                if (!(ls >> v)) throw fail("'" + excerpt(cmd) + "' needs " + std::to_string(n) + " integers");
                if (v < lo || v > hi) throw fail("'" + excerpt(cmd) + "': " + std::to_string(v) + " is out of range");
                out[i] = int(v);
            }
            std::string extra;
            if (ls >> extra) throw fail("unexpected '" + excerpt(extra) + "' after '" + excerpt(cmd) + "'");
        };
        ScriptStep s;
        s.line = line_no;
        if (cmd == "key") {
            std::string name, extra;
            ls >> name;
            for (auto& c : name) c = char(std::toupper(static_cast<unsigned char>(c)));
            auto it = key_names().find(name);
            const std::optional<ui::Key> letter = name.size() == 1 ? ui::letter_key(name[0]) : std::nullopt;
            if (it == key_names().end() && !letter) throw fail("unknown key '" + excerpt(name) + "'");
            if (ls >> extra) throw fail("unexpected '" + excerpt(extra) + "' after the key name");
            s.kind = ScriptStep::Kind::Key;
            s.key = letter ? *letter : it->second;
        } else if (cmd == "click" || cmd == "move") {
            int v[2];
            read_ints(2, -kMaxCoord, kMaxCoord, v);
            s.kind = cmd == "click" ? ScriptStep::Kind::Click : ScriptStep::Kind::Move;
            s.x0 = v[0], s.y0 = v[1];
        } else if (cmd == "drag") {
            int v[4];
            read_ints(4, -kMaxCoord, kMaxCoord, v);
            s.kind = ScriptStep::Kind::Drag;
            s.x0 = v[0], s.y0 = v[1], s.x1 = v[2], s.y1 = v[3];
        } else if (cmd == "wait_frames") {
            int v[1];
            read_ints(1, 0, kMaxWait, v);
            s.kind = ScriptStep::Kind::Wait;
            s.frames = v[0];
        } else if (cmd == "type") {
            std::string rest;
            std::getline(ls, rest);
            if (!rest.empty() && rest[0] == ' ') rest.erase(0, 1);
            s.kind = ScriptStep::Kind::Type;
            s.text = rest;
        } else if (cmd == "screenshot") {
            std::string p, extra;
            if (!(ls >> p)) throw fail("'screenshot' needs a path");
            if (ls >> extra) throw fail("unexpected '" + excerpt(extra) + "' after the path");
            s.kind = ScriptStep::Kind::Screenshot;
            s.text = p;
        } else if (cmd == "wait_tracking") {
            read_ints(0, 0, 0, nullptr);
            s.kind = ScriptStep::Kind::WaitTracking;
        } else if (cmd == "quit") {
            s.kind = ScriptStep::Kind::Quit;
        } else {
            throw fail("unknown command '" + excerpt(cmd) + "'");
        }
        steps.push_back(std::move(s));
    }
    return steps;
}

std::vector<ScriptStep> read_script(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read: " + ec.message());
    if (size > (4u << 20)) throw InputError(path, "larger than 4 MiB; not a script");
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return parse_script(ss.str(), path);
}

ScriptPlayer::FrameActions ScriptPlayer::feed(ui::Context& ui, double ratio, bool tracking_busy) {
    FrameActions act;
    auto px = [&](int v) { return int(std::floor(double(v) * ratio)); };
    while (next_ < steps_.size()) {
        const ScriptStep& s = steps_[next_];
        bool done = true;  // the step is complete after this frame
        switch (s.kind) {
        case ScriptStep::Kind::Key: ui.input_key(s.key); break;
        case ScriptStep::Kind::Move: ui.input_mouse_move(px(s.x0), px(s.y0)); break;
        case ScriptStep::Kind::Type: ui.input_text(s.text); break;
        case ScriptStep::Kind::Click:
            ui.input_mouse_move(px(s.x0), px(s.y0));
            ui.input_mouse_button(phase_ == 0);
            done = phase_ == 1;
            break;
        case ScriptStep::Kind::Drag:
            if (phase_ == 0) {
                ui.input_mouse_move(px(s.x0), px(s.y0));
                ui.input_mouse_button(true);
            } else if (phase_ == 1) {
                ui.input_mouse_move(px(s.x1), px(s.y1));
            } else {
                ui.input_mouse_button(false);
            }
            done = phase_ == 2;
            break;
        case ScriptStep::Kind::Wait:
            if (s.frames == 0) {
                ++next_;
                phase_ = 0;
                continue;
            }
            done = phase_ + 1 >= s.frames;
            break;
        case ScriptStep::Kind::WaitTracking:
            // The frame after the tracker went idle is drawn with its last results.
            done = !tracking_busy;
            break;
        case ScriptStep::Kind::Screenshot: act.screenshot = s.text; break;
        case ScriptStep::Kind::Quit: act.quit = true; break;
        }
        if (done) {
            ++next_;
            phase_ = 0;
        } else {
            ++phase_;
        }
        break;  // one step per frame
    }
    // The script's end closes the view (a screenshot frame first gets drawn and saved).
    if (next_ >= steps_.size() && act.screenshot.empty()) act.quit = true;
    return act;
}

}  // namespace lt
