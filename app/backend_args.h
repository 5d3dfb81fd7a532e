// The command line's compute-backend options, parsed once for `track`, `view` and `drr`:
// --backend cpu|gl, the DRR method (--drr-method for track, --method for drr) and --ncc.
// What they select is made by tracking/backend_factory.h.
#pragma once
#include <optional>
#include <string>

#include "app/args.h"
#include "tracking/backend_factory.h"

namespace lt {

// --backend (absent: `fallback`). UsageError naming --backend otherwise.
BackendKind parse_backend(const Args& a, BackendKind fallback);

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
