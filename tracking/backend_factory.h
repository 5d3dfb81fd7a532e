// The one place a ComputeBackend is made from a choice: `track`, `view`, `drr`, `bench` and the
// workstation's background tracker all go through make_backend (the CLI's --backend parsing
// is app/backend_args.h).
#pragma once
#include <memory>
#include <string>

#include "renderer/drr.h"
#include "renderer/scene.h"
#include "tracking/backend.h"
#include "tracking/gl_ncc.h"
#include "tracking/ncc.h"

namespace lt {

class GlContext;

enum class BackendKind { Cpu, Gl };
std::string to_string(BackendKind k);  // "cpu", "gl"

struct BackendChoice {
    BackendKind kind = BackendKind::Cpu;
    DrrMethod drr_method = DrrMethod::Exact;  // Slices: GL only
    double step_vox = 1.0;                    // trilinear step (DrrOptions::step_vox)
    int threads = 0;                          // CPU DRR threads, 0: all cores
    NccMethod cpu_ncc = NccMethod::Auto;
    GlNccStrategy gl_ncc = GlNccStrategy::Direct;
};

// A backend over `scene` (which must outlive it). GL: computes in `gl` when given (it must be
// current on the calling thread and outlive the backend), else in a headless context of its own
// (GlError when none can be made). UsageError for Slices on the CPU or a step out of range.
std::unique_ptr<ComputeBackend> make_backend(const Scene& scene, const BackendChoice& choice,
                                             GlContext* gl = nullptr);

}  // namespace lt
