// ComputeBackend on the GPU: DRRs by a GL pass (exact path, ray march or two-directional slices) over the
// requested ROI, NCC searches by GlNcc (target uploaded once per set_target, map and peak on
// the GPU, a few numbers read back).
#pragma once
#include <memory>

#include "renderer/gl_context.h"
#include "renderer/scene.h"
#include "tracking/backend.h"
#include "tracking/gl_ncc.h"

namespace lt {

enum class GlDrrMethod {
    Exact,     // per-pixel DDA, the CPU Exact rule (the CPU backend's default)
    Raymarch,  // trilinear, the CPU Trilinear rule at step_vox
    Slices,    // the paper's two-directional slice rendering
};

struct GlBackendOptions {
    GlDrrMethod drr_method = GlDrrMethod::Exact;
    double step_vox = 1.0;  // ray march step (as DrrOptions::step_vox)
    GlNccStrategy ncc = GlNccStrategy::Direct;
};

// Uses `ctx` (which must outlive the backend and be current on the calling thread).
std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, GlContext& ctx, const GlBackendOptions& opts = {});
// Makes and owns a headless EGL context (GlError when none can be made).
std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, const GlBackendOptions& opts = {});

}  // namespace lt
