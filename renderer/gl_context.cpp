#define GL_GLEXT_PROTOTYPES
#define EGL_EGLEXT_PROTOTYPES
#include "renderer/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/errors.h"

namespace lt {

struct GlContext::Impl {
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    bool owns = false;
    std::string pending_error;  // first debug-callback error since the last check()
};

namespace {

bool debug_requested() {
#ifndef NDEBUG
    return true;
#else
    const char* e = std::getenv("LT_GL_DEBUG");
    return e && std::strcmp(e, "0") != 0 && e[0] != '\0';
#endif
}

// Throwing through the driver is undefined: the callback records, check() throws.
void APIENTRY debug_callback(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length,
                               const GLchar* message, const void* user) {
    // Compile/link failures are already thrown with file and line by gl_program.cpp.
    if (type != GL_DEBUG_TYPE_ERROR || source == GL_DEBUG_SOURCE_SHADER_COMPILER) return;
    auto* impl = static_cast<GlContext::Impl*>(const_cast<void*>(user));
    if (impl->pending_error.empty()) impl->pending_error.assign(message, length > 0 ? std::size_t(length) : std::strlen(message));
}

bool has_client_extension(const char* name) {
    const char* ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!ext) return false;
    const std::size_t n = std::strlen(name);
    for (const char* p = std::strstr(ext, name); p; p = std::strstr(p + 1, name))
        if ((p == ext || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

// Tries to make a 4.5 core context on `dpy`; returns it (current) or EGL_NO_CONTEXT.
EGLContext try_context(EGLDisplay dpy, bool debug) {
    EGLint major = 0, minor = 0;
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor)) return EGL_NO_CONTEXT;
    if (!eglBindAPI(EGL_OPENGL_API)) {
        eglTerminate(dpy);
        return EGL_NO_CONTEXT;
    }
    // No surface is ever used (we render into FBOs), so a config is optional.
    EGLConfig cfg = nullptr;
    EGLint ncfg = 0;
    const EGLint cfg_attr[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &ncfg) || ncfg < 1) cfg = nullptr;
    const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_CONTEXT_OPENGL_DEBUG, debug ? EGL_TRUE : EGL_FALSE, EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
    if (ctx == EGL_NO_CONTEXT && debug) {  // a driver may refuse the debug flag: KHR_debug still works
        const EGLint plain_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                     EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, plain_attr);
    }
    if (ctx == EGL_NO_CONTEXT) {
        eglTerminate(dpy);
        return EGL_NO_CONTEXT;
    }
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        eglDestroyContext(dpy, ctx);
        eglTerminate(dpy);
        return EGL_NO_CONTEXT;
    }
    return ctx;
}

std::string gl_string(GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace

void check_gl_compute_enabled() {
    // A machine without GL, on demand (tests, docs/robustness.md): the one place this is read.
    if (const char* off = std::getenv("LT_GL_DISABLE"); off && off[0] && std::strcmp(off, "0") != 0)
        throw GlError("no OpenGL 4.5 core context through EGL (LT_GL_DISABLE is set)");
}

std::unique_ptr<GlContext> GlContext::create_headless() {
    check_gl_compute_enabled();
    const bool debug = debug_requested();
    auto ctx = std::unique_ptr<GlContext>(new GlContext());
    ctx->impl_ = std::make_unique<Impl>();
    ctx->impl_->owns = true;
    std::string tried;

    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    auto attempt = [&](EGLDisplay dpy, const char* platform) {
        tried += std::string(tried.empty() ? "" : ", ") + platform;
        EGLContext c = try_context(dpy, debug);
        if (c == EGL_NO_CONTEXT) return false;
        ctx->impl_->display = dpy;
        ctx->impl_->context = c;
        ctx->info_.platform = platform;
        return true;
    };

    bool ok = false;
    // 1. EGL device platform: a GPU without any window system (NVIDIA). Software devices
    //    (Mesa's swrast device) are left for the surfaceless platform below.
    if (get_platform_display && has_client_extension("EGL_EXT_platform_device")) {
        auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
        EGLint n = 0;
        if (query_devices && query_devices(0, nullptr, &n) && n > 0) {
            std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(n));
            query_devices(n, devices.data(), &n);
            for (EGLint i = 0; i < n && !ok; ++i) {
                const char* exts = query_string ? query_string(devices[std::size_t(i)], EGL_EXTENSIONS) : nullptr;
                if (exts && std::strstr(exts, "EGL_MESA_device_software")) continue;
                ok = attempt(get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[std::size_t(i)], nullptr), "egl-device");
            }
        }
    }
    // 2. Mesa surfaceless (llvmpipe here, or a Mesa GPU driver).
    if (!ok && get_platform_display && has_client_extension("EGL_MESA_platform_surfaceless"))
        ok = attempt(get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), "egl-surfaceless");
    // 3. Whatever the default display is.
    if (!ok) ok = attempt(eglGetDisplay(EGL_DEFAULT_DISPLAY), "egl-default");
    if (!ok) throw GlError("no OpenGL 4.5 core context through EGL (tried " + tried + ")");
    ctx->info_.debug = debug;
    ctx->finish_setup();
    return ctx;
}

std::unique_ptr<GlContext> GlContext::adopt_current(const std::string& platform) {
    auto ctx = std::unique_ptr<GlContext>(new GlContext());
    ctx->impl_ = std::make_unique<Impl>();
    ctx->impl_->owns = false;
    ctx->info_.platform = platform;
    ctx->info_.debug = debug_requested();
    if (!glGetString(GL_VERSION)) throw GlError("adopt_current: no OpenGL context is current on this thread");
    ctx->finish_setup();
    return ctx;
}

void GlContext::finish_setup() {
    info_.vendor = gl_string(GL_VENDOR);
    info_.renderer = gl_string(GL_RENDERER);
    info_.version = gl_string(GL_VERSION);
    GLint major = 0, minor = 0, profile = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
    if (major * 10 + minor < 45 || !(profile & GL_CONTEXT_CORE_PROFILE_BIT))
        throw GlError("OpenGL 4.5 core profile required, got \"" + info_.version + "\" on " + info_.renderer);
    GLint wg = 0;
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 0, &wg);
    if (wg <= 0) throw GlError("compute shaders unavailable on " + info_.renderer);
    if (info_.debug) {
        glEnable(GL_DEBUG_OUTPUT);
        glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);  // errors arrive inside the failing call
        glDebugMessageCallback(debug_callback, impl_.get());
    }
    while (glGetError() != GL_NO_ERROR) {
    }
}

GlContext::~GlContext() {
    if (!impl_) return;
    if (info_.debug) glDebugMessageCallback(nullptr, nullptr);
    if (impl_->owns && impl_->display != EGL_NO_DISPLAY) {
        eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(impl_->display, impl_->context);
        // The display is not terminated: EGL displays are shared per process, and another
        // headless context may still be using it.
    }
}

void GlContext::make_current() {
    if (impl_->owns && !eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context))
        throw GlError("eglMakeCurrent failed");
}

void GlContext::release_current() {
    if (impl_->owns) eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

std::string GlContext::describe() const { return info_.renderer + " | " + info_.version + " | " + info_.platform; }

void GlContext::check(const char* what) {
    const GLenum e = glGetError();
    std::string msg;
    std::swap(msg, impl_->pending_error);
    if (e != GL_NO_ERROR) {
        char hex[16];
        std::snprintf(hex, sizeof hex, "0x%04x", unsigned(e));
        throw GlError(std::string(what) + ": GL error " + hex + (msg.empty() ? "" : " (" + msg + ")"));
    }
    if (!msg.empty()) throw GlError(std::string(what) + ": " + msg);
}

void gl_check(const char* what) {
    const GLenum e = glGetError();
    if (e == GL_NO_ERROR) return;
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%04x", unsigned(e));
    throw GlError(std::string(what) + ": GL error " + hex);
}

}  // namespace lt
