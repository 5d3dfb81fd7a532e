// GLSL programs from the embedded shaders/*.glsl. Compile and link errors are thrown as
// GlError with the shader's file name and line ("drr_raymarch.comp.glsl:42: error: ...").
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace lt {

class GlProgram {
public:
    GlProgram() = default;
    explicit GlProgram(unsigned id) : id_(id) {}
    ~GlProgram();
    GlProgram(GlProgram&& o) noexcept : id_(o.id_) { o.id_ = 0; }
    GlProgram& operator=(GlProgram&& o) noexcept;
    GlProgram(const GlProgram&) = delete;
    GlProgram& operator=(const GlProgram&) = delete;

    unsigned id() const { return id_; }
    void use() const;
    int uniform(const char* name) const;  // -1 when the driver optimised it away

private:
    unsigned id_ = 0;
};

// Compute program from shaders/<file_name>.
GlProgram make_compute_program(std::string_view file_name);
// Same, with preprocessor lines (e.g. "#define NAIVE_F32\n") put after the #version line;
// a #line directive keeps error line numbers those of the file.
GlProgram make_compute_program(std::string_view file_name, std::string_view defines);
// Vertex + fragment program from shaders/<vs_name>, shaders/<fs_name>.
GlProgram make_graphics_program(std::string_view vs_name, std::string_view fs_name);
// Compute program from given source text; `file_name` is only used in error messages.
GlProgram make_compute_program_from_source(std::string_view file_name, std::string_view source);

// Rewrites a driver info log so every "0:LINE(COL): msg" (Mesa) or "0(LINE) : msg" (NVIDIA)
// line reads "<file>:LINE: msg": files[0] is the shader, files[K] the K-th file it #includes,
// whose lines the loader numbers from K·100000 + 1. Lines in neither form are kept as they are.
std::string format_shader_log(const std::vector<std::string>& files, std::string_view log);
std::string format_shader_log(std::string_view file_name, std::string_view log);

}  // namespace lt
