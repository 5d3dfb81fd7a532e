// Draws the UI core's command list with OpenGL 4.5 (needs a current 4.5 core context): one
// font texture, solid rectangles and lines sampling its solid texel so they batch with text,
// scissor for clip commands, and image commands drawing a registered float texture with
// window/level (grey) or a heat map. Called after the compute passes, into the default
// framebuffer (or whatever framebuffer is bound). A backend of the UI core (app/ui/), as in
// Dear ImGui's split: it depends on the core and on the renderer's GL wrappers, never the reverse.
#pragma once
#include <cstdint>
#include <map>
#include <string_view>
#include <vector>

#include "app/ui/commands.h"
#include "app/ui/font.h"
#include "core/image.h"
#include "renderer/gl_program.h"
#include "renderer/gl_resources.h"

namespace lt {

struct UiDrawStats {
    int draw_calls = 0;
    int quads = 0;
};

class UiGlBackend {
public:
    explicit UiGlBackend(const ui::FontAtlas& atlas);  // GlError when shaders fail
    UiGlBackend(const UiGlBackend&) = delete;
    UiGlBackend& operator=(const UiGlBackend&) = delete;

    // Creates or replaces the one-channel float texture behind image commands with this id.
    void upload_image(int texture_id, const ImageF& img);
    // Uses an existing GL texture (e.g. a compute pass's R32F output) for this id; not owned.
    void use_external_texture(int texture_id, unsigned gl_texture);
    void remove_image(int texture_id);
    bool has_image(int texture_id) const { return images_.count(texture_id) != 0; }

    // Clears to `clear` and draws the list over a framebuffer of fb_width x fb_height pixels.
    void draw(const ui::CommandList& list, int fb_width, int fb_height, ui::Color clear = {14, 16, 19, 255});
    const UiDrawStats& last_stats() const { return stats_; }

private:
    struct Vertex {
        float x, y, u, v;
        std::uint8_t r, g, b, a;
    };
    struct Image {
        GlTexture owned;        // uploaded here
        unsigned external = 0;  // someone else's texture (when `owned` is empty)
        int width = 0, height = 0;
        unsigned texture() const { return owned ? owned.id() : external; }
    };
    void flush(int fb_width, int fb_height);
    void push_quad(float x0, float y0, float x1, float y1, float u0, float v0, float u1, float v1, ui::Color c);
    void push_line(const ui::Command& c);
    void push_text(const ui::Command& c, std::string_view text);
    void set_clip(const ui::Rect& r, int fb_width, int fb_height);
    void draw_image(const ui::Command& c, int fb_width, int fb_height);  // its own draw call

    GlProgram ui_program_, image_program_;
    GlVertexArray vao_;
    GlBuffer vbo_;
    GlTexture font_tex_;
    int atlas_w_ = 0, atlas_h_ = 0, atlas_columns_ = 16;
    float solid_u_ = 0, solid_v_ = 0;
    std::vector<Vertex> verts_;
    std::map<int, Image> images_;
    UiDrawStats stats_;
};

// The pixels of the bound read framebuffer (back buffer of the window before the swap),
// RGBA8, row 0 at the top.
std::vector<std::uint8_t> read_framebuffer_rgba8(int width, int height);

}  // namespace lt
