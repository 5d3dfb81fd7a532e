#include "app/backend_args.h"

#include "core/errors.h"

namespace lt {

BackendKind parse_backend(const Args& a, BackendKind fallback) {
    const std::string name = a.str_or("backend", to_string(fallback));
    if (name == "cpu") return BackendKind::Cpu;
    if (name == "gl") return BackendKind::Gl;
    throw UsageError("option --backend: '" + name + "' is not cpu or gl");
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
