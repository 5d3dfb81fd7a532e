#include "tracking/backend_factory.h"

#include "core/errors.h"
#include "tracking/cpu_backend.h"
#include "tracking/gl_backend.h"

namespace lt {

std::string to_string(BackendKind k) { return k == BackendKind::Gl ? "gl" : "cpu"; }

std::unique_ptr<ComputeBackend> make_backend(const Scene& scene, const BackendChoice& c, GlContext* gl) {
    if (c.kind == BackendKind::Gl) {
        GlBackendOptions o;
        o.drr_method = c.drr_method;
        o.step_vox = c.step_vox;
        o.ncc = c.gl_ncc;
        return gl ? make_gl_backend(scene, *gl, o) : make_gl_backend(scene, o);
    }
    if (c.drr_method == DrrMethod::Slices)
        throw UsageError("the CPU backend has no slices DRR: the two-directional slice rendering is a GL pass");
    CpuBackendOptions o;
    o.drr.method = c.drr_method;
    o.drr.step_vox = c.step_vox;
    o.drr.threads = c.threads;
    o.ncc = c.cpu_ncc;
    return std::make_unique<CpuBackend>(scene, o);
}

}  // namespace lt
