// ComputeBackend on the GPU: DRRs by the GL ray march (or the two-directional slices) over the
// requested ROI, NCC searches by GlNcc (target uploaded once per set_target, map and peak on
// the GPU, a few numbers read back).
#pragma once
#include <memory>

#include "renderer/gl_context.h"
#include "renderer/scene.h"
#include "tracking/backend.h"
#include "tracking/gl_ncc.h"

namespace lt {

enum class GlDrrMethod { Raymarch, Slices };

struct GlBackendOptions {
    GlDrrMethod drr_method = GlDrrMethod::Raymarch;
    double step_vox = 1.0;  // ray march step (as DrrOptions::step_vox)
    GlNccStrategy ncc = GlNccStrategy::Direct;
};

// Uses `ctx` (which must outlive the backend and be current on the calling thread).
std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, GlContext& ctx, const GlBackendOptions& opts = {});
// Makes and owns a headless EGL context (GlError when none can be made).
std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, const GlBackendOptions& opts = {});

}  // namespace lt
