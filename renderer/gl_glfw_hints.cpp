// The GLFW window hints of gl_context.h, in a file of their own so that a headless program
// linking the GL passes (tools/gpucheck) pulls in no GLFW.
#include <GLFW/glfw3.h>

#include "renderer/gl_context.h"

namespace lt {

void set_glfw_hints_gl45(bool debug_context) {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, debug_context ? GLFW_TRUE : GLFW_FALSE);
}

}  // namespace lt
