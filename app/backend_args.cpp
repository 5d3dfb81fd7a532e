#include "app/backend_args.h"

#include <cstdio>

#include "core/errors.h"
#include "core/printable.h"
#include "renderer/gl_context.h"

namespace lt {

BackendAsk parse_backend(const Args& a, BackendAsk fallback) {
    if (!a.has("backend")) return fallback;
    const std::string name = a.str("backend");
    if (name == "cpu") return BackendAsk::Cpu;
    if (name == "gl") return BackendAsk::Gl;
    if (name == "auto") return BackendAsk::Auto;
    throw UsageError("option --backend: '" + printable(name) + "' is not cpu, gl or auto");
}

BackendKind resolve_backend(BackendAsk ask, const std::string& command) {
    if (ask == BackendAsk::Cpu) return BackendKind::Cpu;
    if (ask == BackendAsk::Gl) return BackendKind::Gl;
    try {
        GlContext::create_headless();  // made and dropped: the command makes its own
        return BackendKind::Gl;
    } catch (const GlError& e) {
        std::fprintf(stderr, "lungtrack %s: note: no GL (%s); running on the CPU\n", command.c_str(),
                     printable(e.what()).c_str());
        return BackendKind::Cpu;
    }
}

std::optional<DrrMethod> parse_drr_method(const Args& a, const std::string& option, const std::string& fallback,
                                          BackendKind kind, bool allow_auto) {
    const std::string v = a.str_or(option, fallback);
    if (allow_auto && v == "auto") return std::nullopt;
    if (v == "exact") return DrrMethod::Exact;
    if (v == "trilinear") return DrrMethod::Trilinear;
    if (v == "slices") {
        if (kind != BackendKind::Gl)
            throw UsageError("--" + option + " slices: the two-directional slice rendering needs --backend gl");
        return DrrMethod::Slices;
    }
    throw UsageError("option --" + option + ": '" + v + "' is not " + (allow_auto ? "auto, " : "") +
                     "exact, trilinear or slices");
}

void parse_ncc(const Args& a, BackendChoice& c) {
    // Ours (SAT + direct/Fourier numerator) or OpenCV on the CPU; a GlNccStrategy on GL.
    const bool gl = c.kind == BackendKind::Gl;
    const std::string ncc = a.str_or("ncc", gl ? "direct" : "ours");
    if (gl) {
        try {
            c.gl_ncc = parse_gl_ncc_strategy(ncc);
        } catch (const UsageError& e) {
            throw UsageError(std::string("option --ncc: ") + e.what());
        }
    } else if (ncc == "ours")
        c.cpu_ncc = NccMethod::Auto;
    else if (ncc == "opencv")
        c.cpu_ncc = NccMethod::OpenCv;
    else
        throw UsageError("option --ncc: '" + ncc + "' is not ours or opencv (CPU)");
}

std::string ncc_name(const BackendChoice& c) {
    if (c.kind == BackendKind::Gl) return to_string(c.gl_ncc);
    return c.cpu_ncc == NccMethod::OpenCv ? "opencv" : "ours";
}

}  // namespace lt
