// Move-only owners of GL objects (buffers, textures, framebuffers, vertex arrays), DSA style (GL 4.5).
#pragma once
#include <string>
#include <cstddef>

namespace lt {

enum class GlKind { Buffer, Texture, Framebuffer, VertexArray };

template <GlKind K>
class GlObject {
public:
    GlObject() = default;
    ~GlObject() { reset(); }
    GlObject(GlObject&& o) noexcept : id_(o.id_) { o.id_ = 0; }
    GlObject& operator=(GlObject&& o) noexcept {
        if (this != &o) {
            reset();
            id_ = o.id_;
            o.id_ = 0;
        }
        return *this;
    }
    GlObject(const GlObject&) = delete;
    GlObject& operator=(const GlObject&) = delete;

    unsigned id() const { return id_; }
    explicit operator bool() const { return id_ != 0; }
    void reset();
    static GlObject adopt(unsigned id) {
        GlObject o;
        o.id_ = id;
        return o;
    }

private:
    unsigned id_ = 0;
};

using GlBuffer = GlObject<GlKind::Buffer>;
using GlTexture = GlObject<GlKind::Texture>;
using GlFramebuffer = GlObject<GlKind::Framebuffer>;
using GlVertexArray = GlObject<GlKind::VertexArray>;

// Immutable-storage buffer of `bytes` (data may be null), usable as SSBO and for readback.
GlBuffer make_buffer(std::size_t bytes, const void* data = nullptr);
// r32f 3D texture of w*h*d floats (i fastest), nearest filtering, clamp to border 0.
GlTexture make_texture_3d_r32f(int w, int h, int d, const float* data);
// 2D float texture (internal format e.g. GL_R32F, GL_RG32F) of w*h texels, no data.
GlTexture make_texture_2d(unsigned internal_format, int w, int h);

// Framebuffer with `color` as its only attachment; GlError naming `what` when the driver
// reports it incomplete (e.g. a float format it cannot render to).
GlFramebuffer make_framebuffer(const GlTexture& color, const std::string& what);

// Accumulation by additive blending into a float render target (the slice DRR, the blend NCC):
// binds `fbo` with a w x h viewport, clears it to 0, turns depth test, culling and scissor off
// and blending on with glBlendFunc(GL_ONE, GL_ONE). end_additive_pass: blending off, default
// framebuffer bound, texture fetches of the result ordered after the draws.
void begin_additive_pass(const GlFramebuffer& fbo, int w, int h);
void end_additive_pass();

// Reads `bytes` from the start of `buf` (waits for the GPU).
void read_buffer(const GlBuffer& buf, std::size_t offset, std::size_t bytes, void* out);

}  // namespace lt
