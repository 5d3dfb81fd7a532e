// ComputeBackend on the GPU: images live in GPU buffers. DRRs by a GL pass (exact path, ray march
// or two-directional slices) over the requested ROI; resampling, intensification and the fits'
// sums by GlImageOps; NCC searches by GlNcc (SATs built once per target image, map and peak on
// the GPU). The projection goes up once per track(); sums and peaks come back.
#pragma once
#include <memory>

#include "renderer/drr.h"
#include "renderer/gl_context.h"
#include "renderer/scene.h"
#include "tracking/backend.h"
#include "tracking/gl_ncc.h"

namespace lt {

struct GlBackendOptions {
    // Exact: per-pixel DDA (the CPU Exact rule); Trilinear: the ray-march pass (the CPU rule at
    // step_vox); Slices: the paper's two-directional slice rendering.
    DrrMethod drr_method = DrrMethod::Exact;
    double step_vox = 1.0;  // ray march step (as DrrOptions::step_vox)
    GlNccStrategy ncc = GlNccStrategy::Direct;
};

// Uses `ctx` (which must outlive the backend and be current on the calling thread).
std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, GlContext& ctx, const GlBackendOptions& opts = {});
// Makes and owns a headless EGL context (GlError when none can be made).
std::unique_ptr<ComputeBackend> make_gl_backend(const Scene& scene, const GlBackendOptions& opts = {});

}  // namespace lt
