// The command line's compute-backend options, parsed once for `track`, `view` and `drr`:
// --backend cpu|gl|auto, the DRR method (--drr-method for track, --method for drr) and --ncc.
// What they select is made by tracking/backend_factory.h.
#pragma once
#include <optional>
#include <string>

#include "app/args.h"
#include "tracking/backend_factory.h"

namespace lt {

// What --backend asked for: cpu, gl, or auto (GL where it can run, else the CPU).
enum class BackendAsk { Cpu, Gl, Auto };

// --backend cpu|gl|auto (absent: `fallback`). UsageError naming --backend otherwise.
BackendAsk parse_backend(const Args& a, BackendAsk fallback);

// The kind a command whose GL work runs in a headless context of its own (track, drr) uses:
// auto is gl when such a context can be made here, else cpu with a one-line notice on stderr
// ("lungtrack <command>: note: ..."). An explicit gl stays gl: it fails where the context is
// made, with the GlError (status 3).
BackendKind resolve_backend(BackendAsk ask, const std::string& command);

// The DRR method option `option` (without dashes; absent: `fallback`): exact, trilinear, or
// slices (GL only); with allow_auto also "auto", returned as nullopt (the caller picks, e.g.
// default_tracking_drr_method).
std::optional<DrrMethod> parse_drr_method(const Args& a, const std::string& option, const std::string& fallback,
                                          BackendKind kind, bool allow_auto);

// --ncc into `c`: ours|opencv on the CPU (default ours), direct|tiled|blend|fft on GL (default direct).
void parse_ncc(const Args& a, BackendChoice& c);
// The --ncc word of c's NCC for its backend kind (as summary.json records it).
std::string ncc_name(const BackendChoice& c);

}  // namespace lt
