// The workstation's GLFW window with its OpenGL 4.5 core context, and the input it feeds to
// the UI core. Mouse positions are converted from window coordinates to framebuffer pixels
// (HiDPI: the framebuffer may be larger than the window), and the UI scale is the whole
// number nearest to that ratio.
#pragma once
#include <string>

#include "app/ui/ui.h"

struct GLFWwindow;

namespace lt {

struct WindowOptions {
    int width = 1600, height = 1000;  // window coordinates
    std::string title = "lungtrack";
    bool visible = true;
    bool vsync = true;
};

class Window {
public:
    explicit Window(const WindowOptions& opts);  // GlError when no GL 4.5 core window can be made
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    // Polls events; key, character, mouse and scroll events go to `ui` (if set).
    void poll(ui::Context* ui);
    void swap();
    bool should_close() const;
    void request_close();

    int framebuffer_width() const;
    int framebuffer_height() const;
    int window_width() const;
    int window_height() const;
    int ui_scale() const;                // integer HiDPI scale (>= 1)
    double pixel_ratio() const;          // framebuffer pixels per window unit
    static double time_s();

private:
    static void on_key(GLFWwindow* w, int key, int scancode, int action, int mods);
    static void on_char(GLFWwindow* w, unsigned codepoint);
    static void on_cursor(GLFWwindow* w, double x, double y);
    static void on_button(GLFWwindow* w, int button, int action, int mods);
    static void on_scroll(GLFWwindow* w, double dx, double dy);

    GLFWwindow* window_ = nullptr;
    ui::Context* ui_ = nullptr;  // only during poll()
};

}  // namespace lt
