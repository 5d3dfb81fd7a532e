#define GL_GLEXT_PROTOTYPES
#include "renderer/gl_resources.h"

#include <GL/glcorearb.h>

#include <string>

#include "core/errors.h"
#include "renderer/gl_context.h"

namespace lt {

template <>
void GlObject<GlKind::Buffer>::reset() {
    if (id_) glDeleteBuffers(1, &id_);
    id_ = 0;
}
template <>
void GlObject<GlKind::Texture>::reset() {
    if (id_) glDeleteTextures(1, &id_);
    id_ = 0;
}
template <>
void GlObject<GlKind::Framebuffer>::reset() {
    if (id_) glDeleteFramebuffers(1, &id_);
    id_ = 0;
}
template <>
void GlObject<GlKind::VertexArray>::reset() {
    if (id_) glDeleteVertexArrays(1, &id_);
    id_ = 0;
}

GlBuffer make_buffer(std::size_t bytes, const void* data) {
    unsigned id = 0;
    glCreateBuffers(1, &id);
    GlBuffer b = GlBuffer::adopt(id);
    glNamedBufferStorage(id, GLsizeiptr(bytes > 0 ? bytes : 4), data, GL_DYNAMIC_STORAGE_BIT);
    gl_check("glNamedBufferStorage");
    return b;
}

GlTexture make_texture_3d_r32f(int w, int h, int d, const float* data) {
    GLint max_size = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_size);
    if (max_size <= 0) throw GlError("3D texture upload: no OpenGL context is current on this thread");
    if (w < 1 || h < 1 || d < 1 || w > max_size || h > max_size || d > max_size)
        throw GlError("volume of " + std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(d) +
                      " voxels does not fit a 3D texture here (at most " + std::to_string(max_size) + " per axis)");
    unsigned id = 0;
    glCreateTextures(GL_TEXTURE_3D, 1, &id);
    GlTexture t = GlTexture::adopt(id);
    glTextureStorage3D(id, 1, GL_R32F, w, h, d);
    gl_check("glTextureStorage3D (r32f volume)");
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (data) glTextureSubImage3D(id, 0, 0, 0, 0, w, h, d, GL_RED, GL_FLOAT, data);
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(id, wrap, GL_CLAMP_TO_BORDER);
    gl_check("upload r32f volume");
    return t;
}

GlTexture make_texture_2d(unsigned internal_format, int w, int h) {
    unsigned id = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    GlTexture t = GlTexture::adopt(id);
    glTextureStorage2D(id, 1, internal_format, w, h);
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl_check("glTextureStorage2D");
    return t;
}

void read_buffer(const GlBuffer& buf, std::size_t offset, std::size_t bytes, void* out) {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetNamedBufferSubData(buf.id(), GLintptr(offset), GLsizeiptr(bytes), out);
    gl_check("glGetNamedBufferSubData");
}

GlFramebuffer make_framebuffer(const GlTexture& color, const std::string& what) {
    unsigned fbo = 0;
    glCreateFramebuffers(1, &fbo);
    GlFramebuffer f = GlFramebuffer::adopt(fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, color.id(), 0);
    if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GlError(what + ": framebuffer incomplete on this driver");
    return f;
}

void begin_additive_pass(const GlFramebuffer& fbo, int w, int h) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo.id());
    glViewport(0, 0, w, h);
    const float zero[4] = {0, 0, 0, 0};
    glClearNamedFramebufferfv(fbo.id(), GL_COLOR, 0, zero);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    glEnable(GL_BLEND);
    glBlendEquation(GL_FUNC_ADD);
    glBlendFunc(GL_ONE, GL_ONE);
}

void end_additive_pass() {
    glDisable(GL_BLEND);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
}

}  // namespace lt
