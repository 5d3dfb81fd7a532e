// One OpenGL 4.5 core context: headless through EGL (command line, tests, CI) or the
// context of a GLFW window the workstation created. The same passes run on either.
#pragma once
#include <memory>
#include <string>

namespace lt {

struct GlInfo {
    std::string platform;  // "egl-device", "egl-surfaceless", "egl-default" or what adopt_current was told
    std::string vendor, renderer, version;
    bool debug = false;    // KHR_debug callback installed (debug build or LT_GL_DEBUG=1)
};

class GlContext {
public:
    // Headless context. Tries the EGL device platform (NVIDIA), then Mesa's surfaceless
    // platform (llvmpipe), then the default display. Throws GlError when none gives GL 4.5
    // core with compute shaders. Makes the context current on this thread.
    // LT_GL_DISABLE=1 makes it fail as on a machine without GL (check_gl_compute_enabled).
    static std::unique_ptr<GlContext> create_headless();

    // Wraps the context already current on this thread (e.g. after glfwMakeContextCurrent on
    // a window made with set_glfw_hints_gl45()). Does not own it: destroying this object
    // leaves the window's context alone (destroy it, and every GL object made with it, while
    // that context is still current). Throws GlError unless it is GL >= 4.5 core.
    static std::unique_ptr<GlContext> adopt_current(const std::string& platform = "glfw");

    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    // Headless: makes this context current on the calling thread. Adopted: no-op.
    void make_current();
    // Headless: leaves no EGL context current on this thread (do this before making another
    // API's context, e.g. a GLFW window's, current). Adopted: no-op.
    void release_current();
    const GlInfo& info() const { return info_; }
    std::string describe() const;  // "llvmpipe (...) | 4.5 (Core Profile) Mesa ... | egl-surfaceless"

    // Throws GlError naming `what` if glGetError reports an error or the debug callback
    // recorded one since the last check.
    void check(const char* what);

    struct Impl;

private:
    GlContext() = default;
    void finish_setup();
    std::unique_ptr<Impl> impl_;
    GlInfo info_;
};

// LT_GL_DISABLE=1 (tests, docs/robustness.md): GL compute is refused as on a machine without
// OpenGL 4.5, by a GlError from here. create_headless and every GL compute backend call it (a
// window's context still draws the workstation's UI).
void check_gl_compute_enabled();

// GLFW window hints for a GL 4.5 core context (call after glfwInit, before glfwCreateWindow).
void set_glfw_hints_gl45(bool debug_context);

// Throws GlError("<what>: GL error 0x....") if glGetError reports one (any current context).
void gl_check(const char* what);

}  // namespace lt
