// The UI's output: a fixed-capacity list of draw commands (rect, line, text, clip, image),
// rebuilt every frame. Header-only plain data, so the GL backend (lt_renderer) reads it
// without linking the UI core. Overflow never grows the list: the command is dropped and
// `overflowed` is set (the frame is drawn incomplete, and the app can report it).
#pragma once
#include <cstdint>
#include <string_view>
#include <vector>

#include "app/ui/ui_types.h"

namespace lt::ui {

enum class CommandType : std::uint8_t { Rect, Line, Text, Clip, Image };
enum class Colormap : std::uint8_t { Grey, Heat };

struct Command {
    CommandType type = CommandType::Rect;
    Rect rect;            // Rect: the filled area; Clip: the scissor; Image: destination; Text: origin (x, y)
    Color color;          // Rect, Line, Text; Image: tint (alpha = opacity)
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // Line end points (pixel centres)
    int thickness = 1;    // Line width in pixels
    int scale = 1;        // Text: font scale
    std::uint32_t text_offset = 0, text_length = 0;  // Text: bytes in CommandList::text
    int texture_id = 0;   // Image: a handle the app registered with the backend
    float level = 0.f, window = 1.f;  // Image: value `level` maps to mid-grey, `window` the full range
    Colormap colormap = Colormap::Grey;
    float u0 = 0.f, v0 = 0.f, u1 = 1.f, v1 = 1.f;  // Image: the part of the texture shown (0..1, v down)
};

class CommandList {
public:
    explicit CommandList(std::size_t max_commands = 16384, std::size_t max_text_bytes = 1 << 16)
        : max_commands_(max_commands), max_text_(max_text_bytes) {
        commands.reserve(max_commands);
        text.reserve(max_text_bytes);
    }
    void clear() {
        commands.clear();
        text.clear();
        overflowed = false;
    }
    bool push(const Command& c) {
        if (commands.size() >= max_commands_) return overflowed = true, false;
        commands.push_back(c);
        return true;
    }
    bool push_text(Command c, std::string_view s) {
        if (commands.size() >= max_commands_ || text.size() + s.size() > max_text_) return overflowed = true, false;
        c.text_offset = std::uint32_t(text.size());
        c.text_length = std::uint32_t(s.size());
        text.insert(text.end(), s.begin(), s.end());
        commands.push_back(c);
        return true;
    }
    std::string_view text_of(const Command& c) const { return std::string_view(text.data() + c.text_offset, c.text_length); }
    std::size_t capacity() const { return max_commands_; }

    std::vector<Command> commands;
    std::vector<char> text;
    bool overflowed = false;

private:
    std::size_t max_commands_, max_text_;
};

}  // namespace lt::ui
