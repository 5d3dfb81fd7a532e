#include "gl/gl_test_env.h"

#include <cstdlib>
#include <memory>

namespace lt::test {

GlContext& gl() {
    static std::unique_ptr<GlContext> ctx = [] {
        setenv("LT_GL_DEBUG", "1", 0);
        return GlContext::create_headless();
    }();
    ctx->make_current();
    return *ctx;
}

}  // namespace lt::test
