#include "app/window.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/errors.h"
#include "renderer/gl_context.h"

namespace lt {

namespace {
std::string last_glfw_error() {
    const char* msg = nullptr;
    glfwGetError(&msg);
    return msg ? msg : "unknown GLFW error";
}

bool map_key(int glfw_key, ui::Key& out) {
    switch (glfw_key) {
    case GLFW_KEY_LEFT: out = ui::Key::Left; return true;
    case GLFW_KEY_RIGHT: out = ui::Key::Right; return true;
    case GLFW_KEY_UP: out = ui::Key::Up; return true;
    case GLFW_KEY_DOWN: out = ui::Key::Down; return true;
    case GLFW_KEY_PAGE_UP: out = ui::Key::PageUp; return true;
    case GLFW_KEY_PAGE_DOWN: out = ui::Key::PageDown; return true;
    case GLFW_KEY_HOME: out = ui::Key::Home; return true;
    case GLFW_KEY_END: out = ui::Key::End; return true;
    case GLFW_KEY_SPACE: out = ui::Key::Space; return true;
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER: out = ui::Key::Enter; return true;
    case GLFW_KEY_ESCAPE: out = ui::Key::Escape; return true;
    case GLFW_KEY_BACKSPACE: out = ui::Key::Backspace; return true;
    case GLFW_KEY_DELETE: out = ui::Key::Delete; return true;
    case GLFW_KEY_TAB: out = ui::Key::Tab; return true;
    default:
        // GLFW's letter keys are their upper-case ASCII codes.
        if (glfw_key >= GLFW_KEY_A && glfw_key <= GLFW_KEY_Z) {
            out = *ui::letter_key(char('A' + (glfw_key - GLFW_KEY_A)));
            return true;
        }
        return false;
    }
}
}  // namespace

Window::Window(const WindowOptions& opts) {
    if (!glfwInit()) throw GlError("cannot initialise GLFW (no display? run under xvfb-run): " + last_glfw_error());
    set_glfw_hints_gl45(false);  // the GL engineer's hints: the same 4.5 core context as headless
    glfwWindowHint(GLFW_VISIBLE, opts.visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, 0);
    window_ = glfwCreateWindow(opts.width, opts.height, opts.title.c_str(), nullptr, nullptr);
    if (!window_) {
        const std::string why = last_glfw_error();
        glfwTerminate();
        throw GlError("cannot create a GL 4.5 core window: " + why);
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(opts.vsync ? 1 : 0);
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, on_key);
    glfwSetCharCallback(window_, on_char);
    glfwSetCursorPosCallback(window_, on_cursor);
    glfwSetMouseButtonCallback(window_, on_button);
    glfwSetScrollCallback(window_, on_scroll);
}

Window::~Window() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

void Window::poll(ui::Context* ui) {
    ui_ = ui;
    glfwPollEvents();
    ui_ = nullptr;
}

void Window::swap() { glfwSwapBuffers(window_); }
bool Window::should_close() const { return glfwWindowShouldClose(window_); }
void Window::request_close() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }

int Window::framebuffer_width() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
}
int Window::framebuffer_height() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
}
int Window::window_width() const {
    int w = 0, h = 0;
    glfwGetWindowSize(window_, &w, &h);
    return w;
}
int Window::window_height() const {
    int w = 0, h = 0;
    glfwGetWindowSize(window_, &w, &h);
    return h;
}

double Window::pixel_ratio() const {
    const int ww = window_width();
    return ww > 0 ? double(framebuffer_width()) / double(ww) : 1.0;
}

int Window::ui_scale() const {
    // macOS/Wayland report HiDPI as a larger framebuffer; X11 as a content scale (Xft.dpi / 96).
    float cx = 1.f, cy = 1.f;
    glfwGetWindowContentScale(window_, &cx, &cy);
    const int s = std::max(int(std::lround(pixel_ratio())), int(std::lround(cx)));
    return s < 1 ? 1 : s;
}

double Window::time_s() { return glfwGetTime(); }

void Window::on_key(GLFWwindow* w, int key, int, int action, int) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (!self || !self->ui_ || (action != GLFW_PRESS && action != GLFW_REPEAT)) return;
    ui::Key k;
    if (map_key(key, k)) self->ui_->input_key(k);
}

void Window::on_char(GLFWwindow* w, unsigned cp) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (!self || !self->ui_ || cp < 32 || cp > 126) return;
    const char c = char(cp);
    self->ui_->input_text(std::string_view(&c, 1));
}

void Window::on_cursor(GLFWwindow* w, double x, double y) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (!self || !self->ui_) return;
    const double r = self->pixel_ratio();
    self->ui_->input_mouse_move(int(std::floor(x * r)), int(std::floor(y * r)));
}

void Window::on_button(GLFWwindow* w, int button, int action, int) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (!self || !self->ui_ || button != GLFW_MOUSE_BUTTON_LEFT) return;
    self->ui_->input_mouse_button(action == GLFW_PRESS);
}

void Window::on_scroll(GLFWwindow* w, double, double dy) {
    auto* self = static_cast<Window*>(glfwGetWindowUserPointer(w));
    if (!self || !self->ui_) return;
    self->ui_->input_scroll(int(std::lround(dy)));
}

}  // namespace lt
