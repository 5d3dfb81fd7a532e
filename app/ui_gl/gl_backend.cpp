#include "app/ui_gl/gl_backend.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.h"
#include "renderer/gl_context.h"

namespace lt {

UiGlBackend::UiGlBackend(const ui::FontAtlas& atlas) {
    ui_program_ = make_graphics_program("ui.vert.glsl", "ui_text.frag.glsl");
    image_program_ = make_graphics_program("ui.vert.glsl", "ui_image.frag.glsl");

    atlas_w_ = atlas.width;
    atlas_h_ = atlas.height;
    atlas_columns_ = atlas.columns;
    solid_u_ = (float(atlas.solid_x) + 0.5f) / float(atlas.width);
    solid_v_ = (float(atlas.solid_y) + 0.5f) / float(atlas.height);
    // Nearest (make_texture_2d): whole-pixel scaling keeps the bitmap crisp and identical to
    // the CPU rendering.
    font_tex_ = make_texture_2d(GL_R8, atlas.width, atlas.height);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(font_tex_.id(), 0, 0, 0, atlas.width, atlas.height, GL_RED, GL_UNSIGNED_BYTE, atlas.coverage.data());
    glTextureParameteri(font_tex_.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(font_tex_.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

    unsigned id = 0;
    glCreateBuffers(1, &id);  // not make_buffer: the vertices are re-specified every flush
    vbo_ = GlBuffer::adopt(id);
    glCreateVertexArrays(1, &id);
    vao_ = GlVertexArray::adopt(id);
    const unsigned vao = vao_.id();
    glVertexArrayVertexBuffer(vao, 0, vbo_.id(), 0, sizeof(Vertex));
    glEnableVertexArrayAttrib(vao, 0);
    glEnableVertexArrayAttrib(vao, 1);
    glEnableVertexArrayAttrib(vao, 2);
    glVertexArrayAttribFormat(vao, 0, 2, GL_FLOAT, GL_FALSE, offsetof(Vertex, x));
    glVertexArrayAttribFormat(vao, 1, 2, GL_FLOAT, GL_FALSE, offsetof(Vertex, u));
    glVertexArrayAttribFormat(vao, 2, 4, GL_UNSIGNED_BYTE, GL_TRUE, offsetof(Vertex, r));
    glVertexArrayAttribBinding(vao, 0, 0);
    glVertexArrayAttribBinding(vao, 1, 0);
    glVertexArrayAttribBinding(vao, 2, 0);
    verts_.reserve(6 * 4096);
    gl_check("UI backend set-up");
}

void UiGlBackend::upload_image(int id, const ImageF& img) {
    if (img.empty()) throw GlError("upload_image: empty image");
    auto it = images_.find(id);
    if (it != images_.end() && (!it->second.owned || it->second.width != img.width || it->second.height != img.height)) {
        images_.erase(it);
        it = images_.end();
    }
    if (it == images_.end()) {
        Image im;
        // Nearest (make_texture_2d): a physicist wants to see the detector's pixels, not an
        // interpolation.
        im.owned = make_texture_2d(GL_R32F, img.width, img.height);
        glTextureParameteri(im.owned.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(im.owned.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        im.width = img.width;
        im.height = img.height;
        it = images_.emplace(id, std::move(im)).first;
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage2D(it->second.texture(), 0, 0, 0, img.width, img.height, GL_RED, GL_FLOAT, img.px.data());
}

void UiGlBackend::use_external_texture(int id, unsigned gl_texture) {
    Image im;
    im.external = gl_texture;
    images_.insert_or_assign(id, std::move(im));
}

void UiGlBackend::remove_image(int id) { images_.erase(id); }

void UiGlBackend::push_quad(float x0, float y0, float x1, float y1, float u0, float v0, float u1, float v1, ui::Color c) {
    const Vertex a{x0, y0, u0, v0, c.r, c.g, c.b, c.a}, b{x1, y0, u1, v0, c.r, c.g, c.b, c.a};
    const Vertex d{x0, y1, u0, v1, c.r, c.g, c.b, c.a}, e{x1, y1, u1, v1, c.r, c.g, c.b, c.a};
    verts_.insert(verts_.end(), {a, b, e, a, e, d});
    ++stats_.quads;
}

void UiGlBackend::flush(int fb_w, int fb_h) {
    if (verts_.empty()) return;
    glNamedBufferData(vbo_.id(), GLsizeiptr(verts_.size() * sizeof(Vertex)), verts_.data(), GL_STREAM_DRAW);
    ui_program_.use();
    glUniform2f(ui_program_.uniform("fb_size"), float(fb_w), float(fb_h));
    glBindTextureUnit(0, font_tex_.id());
    glBindVertexArray(vao_.id());
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(verts_.size()));
    ++stats_.draw_calls;
    verts_.clear();
}

void UiGlBackend::push_line(const ui::Command& c) {
    // A quad around the segment between pixel centres, widened by the thickness and extended
    // by half of it at both ends (square caps).
    const float ax = float(c.x0) + 0.5f, ay = float(c.y0) + 0.5f, bx = float(c.x1) + 0.5f, by = float(c.y1) + 0.5f;
    float dx = bx - ax, dy = by - ay;
    const float len = std::sqrt(dx * dx + dy * dy);
    if (len < 1e-6f) {
        dx = 1.f, dy = 0.f;
    } else {
        dx /= len, dy /= len;
    }
    const float h = 0.5f * float(c.thickness), nx = -dy * h, ny = dx * h, ex = dx * h, ey = dy * h;
    const ui::Color col = c.color;
    const Vertex p0{ax - ex + nx, ay - ey + ny, solid_u_, solid_v_, col.r, col.g, col.b, col.a};
    const Vertex p1{bx + ex + nx, by + ey + ny, solid_u_, solid_v_, col.r, col.g, col.b, col.a};
    const Vertex p2{bx + ex - nx, by + ey - ny, solid_u_, solid_v_, col.r, col.g, col.b, col.a};
    const Vertex p3{ax - ex - nx, ay - ey - ny, solid_u_, solid_v_, col.r, col.g, col.b, col.a};
    verts_.insert(verts_.end(), {p0, p1, p2, p0, p2, p3});
    ++stats_.quads;
}

void UiGlBackend::push_text(const ui::Command& c, std::string_view s) {
    const float cell_u = float(ui::kGlyphW) / float(atlas_w_), cell_v = float(ui::kGlyphH) / float(atlas_h_);
    const float gw = float(ui::kGlyphW * c.scale), gh = float(ui::kGlyphH * c.scale);
    float x = float(c.rect.x), y = float(c.rect.y);
    for (char ch : s) {
        if (ch == '\n') {
            x = float(c.rect.x);
            y += gh;
            continue;
        }
        int code = static_cast<unsigned char>(ch);
        if (code < ui::kFirstChar || code > ui::kLastChar) code = '?';
        if (code != ' ') {
            const int g = code - ui::kFirstChar;
            const float u0 = float(g % atlas_columns_) * cell_u, v0 = float(g / atlas_columns_) * cell_v;
            push_quad(x, y, x + gw, y + gh, u0, v0, u0 + cell_u, v0 + cell_v, c.color);
        }
        x += gw;
    }
}

void UiGlBackend::set_clip(const ui::Rect& r, int fb_w, int fb_h) {
    flush(fb_w, fb_h);
    if (r.x <= 0 && r.y <= 0 && r.x + r.w >= fb_w && r.y + r.h >= fb_h) {
        glDisable(GL_SCISSOR_TEST);
    } else {
        glEnable(GL_SCISSOR_TEST);
        // GL's scissor origin is the bottom-left corner.
        glScissor(r.x, fb_h - (r.y + r.h), std::max(0, r.w), std::max(0, r.h));
    }
}

void UiGlBackend::draw_image(const ui::Command& c, int fb_w, int fb_h) {
    auto it = images_.find(c.texture_id);
    if (it == images_.end()) return;  // not uploaded yet: nothing to draw
    flush(fb_w, fb_h);
    push_quad(float(c.rect.x), float(c.rect.y), float(c.rect.x + c.rect.w), float(c.rect.y + c.rect.h), c.u0, c.v0, c.u1,
              c.v1, c.color);
    glNamedBufferData(vbo_.id(), GLsizeiptr(verts_.size() * sizeof(Vertex)), verts_.data(), GL_STREAM_DRAW);
    image_program_.use();
    glUniform2f(image_program_.uniform("fb_size"), float(fb_w), float(fb_h));
    glUniform1f(image_program_.uniform("level"), c.level);
    glUniform1f(image_program_.uniform("window"), c.window);
    glUniform1i(image_program_.uniform("colormap"), c.colormap == ui::Colormap::Heat ? 1 : 0);
    glBindTextureUnit(0, it->second.texture());
    glBindVertexArray(vao_.id());
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(verts_.size()));
    ++stats_.draw_calls;
    verts_.clear();
}

void UiGlBackend::draw(const ui::CommandList& list, int fb_w, int fb_h, ui::Color clear) {
    stats_ = {};
    // The compute passes share this context (slice DRRs draw into their own framebuffer):
    // draw into the window's framebuffer whatever they left bound.
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, fb_w, fb_h);
    glDisable(GL_SCISSOR_TEST);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glClearColor(clear.r / 255.f, clear.g / 255.f, clear.b / 255.f, clear.a / 255.f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

    for (const ui::Command& c : list.commands) {
        switch (c.type) {
        case ui::CommandType::Rect:
            push_quad(float(c.rect.x), float(c.rect.y), float(c.rect.x + c.rect.w), float(c.rect.y + c.rect.h), solid_u_,
                      solid_v_, solid_u_, solid_v_, c.color);
            break;
        case ui::CommandType::Line: push_line(c); break;
        case ui::CommandType::Text: push_text(c, list.text_of(c)); break;
        case ui::CommandType::Clip: set_clip(c.rect, fb_w, fb_h); break;
        case ui::CommandType::Image: draw_image(c, fb_w, fb_h); break;
        }
    }
    flush(fb_w, fb_h);
    glDisable(GL_SCISSOR_TEST);
    glBindVertexArray(0);
    glUseProgram(0);
    gl_check("UI draw");
}

std::vector<std::uint8_t> read_framebuffer_rgba8(int w, int h) {
    std::vector<std::uint8_t> bottom_up(std::size_t(w) * std::size_t(h) * 4), out(bottom_up.size());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
    const std::size_t row = std::size_t(w) * 4;
    for (int y = 0; y < h; ++y)
        std::copy_n(bottom_up.data() + std::size_t(h - 1 - y) * row, row, out.data() + std::size_t(y) * row);
    gl_check("read_framebuffer_rgba8");
    return out;
}

}  // namespace lt
