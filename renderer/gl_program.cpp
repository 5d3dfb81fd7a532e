#define GL_GLEXT_PROTOTYPES
#include "renderer/gl_program.h"

#include <GL/glcorearb.h>

#include <cctype>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/errors.h"
#include "shaders/embedded.h"

namespace lt {

GlProgram::~GlProgram() {
    if (id_) glDeleteProgram(id_);
}

GlProgram& GlProgram::operator=(GlProgram&& o) noexcept {
    if (this != &o) {
        if (id_) glDeleteProgram(id_);
        id_ = o.id_;
        o.id_ = 0;
    }
    return *this;
}

void GlProgram::use() const { glUseProgram(id_); }
int GlProgram::uniform(const char* name) const { return glGetUniformLocation(id_, name); }

namespace {

// Parses the leading "S:LINE(" or "S(LINE)" of a log line (S: the source string, always 0 here);
// returns the line and sets the source string and where the message starts, or -1.
int parse_log_line(std::string_view s, std::size_t& source, std::size_t& msg_start) {
    std::size_t p = 0;
    while (p < s.size() && std::isdigit(static_cast<unsigned char>(s[p]))) ++p;  // source string index
    if (p == 0 || p >= s.size() || p > 6) return -1;
    source = std::size_t(std::stoul(std::string(s.substr(0, p))));
    const bool mesa = s[p] == ':';
    if (!mesa && s[p] != '(') return -1;
    std::size_t q = ++p;
    while (q < s.size() && std::isdigit(static_cast<unsigned char>(s[q]))) ++q;
    if (q == p || q >= s.size()) return -1;
    const int line = std::stoi(std::string(s.substr(p, q - p)));
    if (mesa) {
        if (s[q] != '(') return -1;
        q = s.find(')', q);
        if (q == std::string_view::npos) return -1;
        ++q;
    } else {
        if (s[q] != ')') return -1;
        ++q;
    }
    while (q < s.size() && (s[q] == ' ' || s[q] == ':')) ++q;
    msg_start = q;
    return line;
}

std::string shader_log(unsigned shader) {
    GLint n = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &n);
    std::string log(std::size_t(n > 0 ? n : 0), '\0');
    if (n > 0) glGetShaderInfoLog(shader, n, nullptr, log.data());
    while (!log.empty() && log.back() == '\0') log.pop_back();
    return log;
}

std::string program_log(unsigned program) {
    GLint n = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &n);
    std::string log(std::size_t(n > 0 ? n : 0), '\0');
    if (n > 0) glGetProgramInfoLog(program, n, nullptr, log.data());
    while (!log.empty() && log.back() == '\0') log.pop_back();
    return log;
}

std::string_view shader_source(std::string_view file_name) {
    std::string_view src = embedded_shader(file_name);
    if (src.empty()) throw GlError("shader \"" + std::string(file_name) + "\" is not embedded in this build");
    return src;
}

// Lines of the K-th included file are numbered from K·kIncludeLineBase + 1 (`#line`), so a
// driver log's line number says which file it is in. (Not GLSL's source-string number of
// `#line N S`: Mesa reports source string 0 regardless.)
constexpr int kIncludeLineBase = 100000;

// Replaces each `#include "name"` line by that embedded file (files[K], K = 1, 2, ...; files[0]
// is the including file), then `#line` back, so driver logs name the file and line of each
// error. Included files include nothing.
std::string expand_includes(std::string_view source, std::vector<std::string>& files) {
    std::string out;
    int next_line = 1;  // the number GLSL gives the next line of the including file
    std::size_t start = 0;
    while (start < source.size()) {
        std::size_t end = source.find('\n', start);
        if (end == std::string_view::npos) end = source.size();
        const std::string_view line = source.substr(start, end - start);
        start = end + 1;
        if (line.rfind("#line ", 0) == 0) {
            next_line = std::atoi(std::string(line.substr(6)).c_str());
            out.append(line).append("\n");
            continue;
        }
        const int this_line = next_line++;
        if (line.rfind("#include \"", 0) != 0) {
            out.append(line).append("\n");
            continue;
        }
        const std::size_t close = line.find('"', 10);
        if (close == std::string_view::npos) throw GlError(files[0] + ":" + std::to_string(this_line) + ": malformed #include");
        const std::string name(line.substr(10, close - 10));
        const std::string_view text = shader_source(name);
        if (text.find("#include") != std::string_view::npos)
            throw GlError(name + ": an included shader file must not include another");
        files.push_back(name);
        out += "#line " + std::to_string(int(files.size() - 1) * kIncludeLineBase + 1) + "\n";
        out.append(text);
        if (!text.empty() && text.back() != '\n') out += '\n';
        out += "#line " + std::to_string(next_line) + "\n";
    }
    return out;
}

unsigned compile(GLenum stage, std::string_view file_name, std::string_view source) {
    std::vector<std::string> files{std::string(file_name)};
    const std::string text = expand_includes(source, files);
    const unsigned sh = glCreateShader(stage);
    const char* ptr = text.data();
    const GLint len = GLint(text.size());
    glShaderSource(sh, 1, &ptr, &len);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        const std::string log = format_shader_log(files, shader_log(sh));
        glDeleteShader(sh);
        throw GlError("shader compile failed: " + log);
    }
    return sh;
}

GlProgram link(const std::vector<unsigned>& shaders, std::string_view what) {
    const unsigned prog = glCreateProgram();
    for (unsigned s : shaders) glAttachShader(prog, s);
    glLinkProgram(prog);
    for (unsigned s : shaders) {
        glDetachShader(prog, s);
        glDeleteShader(s);
    }
    GLint ok = 0;
    glGetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        const std::string log = program_log(prog);
        glDeleteProgram(prog);
        throw GlError("program link failed (" + std::string(what) + "): " + format_shader_log(what, log));
    }
    return GlProgram(prog);
}

}  // namespace

std::string format_shader_log(const std::vector<std::string>& files, std::string_view log) {
    std::string out;
    std::size_t start = 0;
    while (start < log.size()) {
        std::size_t end = log.find('\n', start);
        if (end == std::string_view::npos) end = log.size();
        std::string_view line = log.substr(start, end - start);
        std::size_t source = 0, msg = 0;
        const int n = parse_log_line(line, source, msg);
        if (!line.empty()) {
            if (!out.empty()) out += "; ";
            const std::size_t k = n >= 0 ? std::size_t(n / kIncludeLineBase) : 0;
            if (n >= 0 && source == 0 && k < files.size())
                out += files[k] + ":" + std::to_string(n % kIncludeLineBase) + ": " + std::string(line.substr(msg));
            else
                out += std::string(line);
        }
        start = end + 1;
    }
    return out.empty() ? (files.empty() ? std::string("?") : files[0]) + ": (empty driver log)" : out;
}

std::string format_shader_log(std::string_view file_name, std::string_view log) {
    return format_shader_log(std::vector<std::string>{std::string(file_name)}, log);
}

GlProgram make_compute_program_from_source(std::string_view file_name, std::string_view source) {
    return link({compile(GL_COMPUTE_SHADER, file_name, source)}, file_name);
}

GlProgram make_compute_program(std::string_view file_name) {
    return make_compute_program_from_source(file_name, shader_source(file_name));
}

GlProgram make_compute_program(std::string_view file_name, std::string_view defines) {
    const std::string_view src = shader_source(file_name);
    const std::size_t eol = src.find('\n');
    if (eol == std::string_view::npos) throw GlError(std::string(file_name) + ": no #version line");
    std::string text(src.substr(0, eol + 1));
    text += defines;
    if (!defines.empty() && defines.back() != '\n') text += '\n';
    text += "#line 2\n";
    text += src.substr(eol + 1);
    return make_compute_program_from_source(file_name, text);
}

GlProgram make_graphics_program(std::string_view vs_name, std::string_view fs_name) {
    const unsigned vs = compile(GL_VERTEX_SHADER, vs_name, shader_source(vs_name));
    unsigned fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, fs_name, shader_source(fs_name));
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    return link({vs, fs}, std::string(vs_name) + " + " + std::string(fs_name));
}

}  // namespace lt
