#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "core/errors.h"
#include "gl/gl_test_env.h"
#include "renderer/gl_program.h"

using namespace lt;

TEST(GlContext, HeadlessGives45CoreWithCompute) {
    GlContext& ctx = test::gl();  // throws (test fails) when no context can be made
    std::printf("[ GL ] %s\n", ctx.describe().c_str());
    EXPECT_FALSE(ctx.info().renderer.empty());
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    EXPECT_GE(major * 10 + minor, 45);
    EXPECT_TRUE(ctx.info().platform.rfind("egl-", 0) == 0) << ctx.info().platform;
    EXPECT_TRUE(ctx.info().debug);
}

TEST(GlContext, ErrorsBecomeGlError) {
    GlContext& ctx = test::gl();
    EXPECT_NO_THROW(ctx.check("clean state"));
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 987654u);  // not a buffer name: GL_INVALID_OPERATION
    try {
        ctx.check("bad bind");
        ADD_FAILURE() << "no GlError after an invalid call";
    } catch (const GlError& e) {
        EXPECT_NE(std::string(e.what()).find("bad bind"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(ctx.check("after the error was reported"));
}

TEST(GlProgram, CompileErrorNamesFileAndLine) {
    test::gl();
    const char* src =
        "#version 450\n"
        "layout(local_size_x = 1) in;\n"
        "void main() {\n"
        "    float x = undeclared_thing;\n"
        "}\n";
    try {
        make_compute_program_from_source("broken.comp.glsl", src);
        ADD_FAILURE() << "a broken shader compiled";
    } catch (const GlError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("broken.comp.glsl:4:"), std::string::npos) << m;
    }
}

// An error after an #include keeps the including file's own line number; an error inside the
// included file names that file (source string 1); an unknown include is refused by name.
TEST(GlProgram, IncludedFilesKeepFileAndLineInErrors) {
    test::gl();
    const char* after =
        "#version 450\n"
        "layout(local_size_x = 1) in;\n"
        "#include \"drr_ray.glsl\"\n"
        "void main() {\n"
        "    float x = undeclared_thing;\n"
        "}\n";
    try {
        make_compute_program_from_source("after.comp.glsl", after);
        ADD_FAILURE() << "a broken shader compiled";
    } catch (const GlError& e) {
        EXPECT_NE(std::string(e.what()).find("after.comp.glsl:5:"), std::string::npos) << e.what();
    }
    // drr_ray.glsl declares src_i as a vec3: redeclaring it first makes the driver complain there.
    const char* clash =
        "#version 450\n"
        "layout(local_size_x = 1) in;\n"
        "uniform float src_i;\n"
        "#include \"drr_ray.glsl\"\n"
        "void main() {}\n";
    try {
        make_compute_program_from_source("clash.comp.glsl", clash);
        ADD_FAILURE() << "a shader redeclaring an included uniform compiled";
    } catch (const GlError& e) {
        EXPECT_NE(std::string(e.what()).find("drr_ray.glsl:4:"), std::string::npos) << e.what();
    }
    EXPECT_THROW(make_compute_program_from_source("x.comp.glsl", "#version 450\n#include \"no_such.glsl\"\n"), GlError);
    EXPECT_EQ(format_shader_log(std::vector<std::string>{"a.glsl", "b.glsl"}, "0:100003(2): error: e"), "b.glsl:3: error: e");
    EXPECT_EQ(format_shader_log(std::vector<std::string>{"a.glsl", "b.glsl"}, "0(7) : error: f"), "a.glsl:7: error: f");
}

TEST(GlProgram, LogFormatsOfMesaAndNvidia) {
    const std::string mesa = format_shader_log("a.glsl", "0:12(5): error: `x' undeclared\n0:13(1): warning: y\n");
    EXPECT_EQ(mesa, "a.glsl:12: error: `x' undeclared; a.glsl:13: warning: y");
    const std::string nv = format_shader_log("b.glsl", "0(7) : error C1008: undefined variable \"x\"");
    EXPECT_EQ(nv, "b.glsl:7: error C1008: undefined variable \"x\"");
    EXPECT_EQ(format_shader_log("c.glsl", "plain text"), "plain text");
}

TEST(GlProgram, EveryEmbeddedShaderBuilds) {
    test::gl();
    for (const char* name : {"drr_raymarch.comp.glsl", "drr_exact.comp.glsl", "drr_adjust.comp.glsl", "sat_build.comp.glsl",
                             "sat_window_std.comp.glsl", "ncc_map.comp.glsl", "ncc_peak.comp.glsl",
                             "histeq.comp.glsl"})
        EXPECT_NO_THROW(make_compute_program(name)) << name;
    // Files with variants build in each (and only with one chosen).
    for (const char* d : {"#define CROP_BILINEAR\n", "#define DOWNSAMPLE2\n", "#define SUBTRACT_MODEL\n"})
        EXPECT_NO_THROW(make_compute_program("image_ops.comp.glsl", d)) << d;
    for (const char* d : {"#define CENTROID\n", "#define STRUCTURE\n", "#define INTENSITY_STATS\n", "#define INTENSITY\n",
                          "#define ALIGNMENT\n", "#define ZERO_MEAN\n"})
        EXPECT_NO_THROW(make_compute_program("image_sums.comp.glsl", d)) << d;
    EXPECT_THROW(make_compute_program("image_sums.comp.glsl"), GlError);
    EXPECT_NO_THROW(make_graphics_program("drr_slices.vert.glsl", "drr_slices.frag.glsl"));
    EXPECT_THROW(make_compute_program("no_such_shader.glsl"), GlError);
}
