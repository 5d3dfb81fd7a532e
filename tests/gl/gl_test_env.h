// The one headless GL context of the GL tests (EGL surfaceless on llvmpipe in CI).
// Creating it throws GlError when no context can be made: the tests then FAIL, never skip.
#pragma once
#include "renderer/gl_context.h"

namespace lt::test {
GlContext& gl();  // created on first use, with LT_GL_DEBUG=1 so KHR_debug errors are caught
}
