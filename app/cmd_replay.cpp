// `lungtrack replay --from SERIES_DIR --to DIR [--fps F]`: a recorded series written into a folder
// the way a scanner writes it (issue #15), for `track --follow` and `view --follow`: geometry.json
// first (every planned frame listed), then each frame file at its own time (time_s of the
// geometry, or F frames per second), by a temporary name and a rename, so a follower never sees
// a partial frame from us.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>

#include "app/args.h"
#include "app/commands.h"
#include "app/progress.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "io/geometry_json.h"

namespace lt {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Every frame its own file, inside the series folder: what can be replayed one by one.
void check_replayable(const CbctGeometry& g, const std::string& geometry_path) {
    std::set<std::string> seen;
    for (const ProjectionEntry& e : g.projections) {
        const fs::path p(e.file);
        if (p.is_absolute() || std::any_of(p.begin(), p.end(), [](const fs::path& part) { return part == ".."; }))
            throw InputError(geometry_path, "frame file '" + e.file + "' is not inside the series folder: cannot replay it");
        if (e.index_in_file >= 0 || !seen.insert(p.lexically_normal().string()).second)
            throw InputError(geometry_path, "frame file '" + e.file + "' holds several frames: replay writes one file per frame");
        const std::string ext = p.extension().string();
        if (ext == ".mhd" || ext == ".MHD")
            throw InputError(geometry_path, "frame file '" + e.file + "' keeps its pixels in another file: replay needs one file per frame");
    }
}

// Seconds after the first frame at which each frame is written.
std::vector<double> frame_times(const CbctGeometry& g, double fps, const std::string& geometry_path) {
    std::vector<double> t(g.projections.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
        t[i] = fps > 0.0 ? double(i) / fps : g.projections[i].time_s - g.projections[0].time_s;
        if (fps <= 0.0 && i > 0 && !(t[i] > t[i - 1]))
            throw UsageError("the time_s of " + geometry_path + " do not increase (frame " + std::to_string(i) +
                             "): give the frame rate with --fps");
    }
    return t;
}

std::string read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open frame file");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw InputError(path, "cannot read frame file");
    return bytes;
}

}  // namespace

int cmd_replay(const CommandArgs& argv) {
    const Args a(argv, {"from", "to", "fps"}, {"quiet"});
    const fs::path from = a.str("from"), to = a.str("to");
    const double fps = a.number_or("fps", 0.0, 0.001, 10000.0);
    const std::string geometry_path = (fs::is_directory(from) ? from / "geometry.json" : from).string();
    const CbctGeometry g = read_geometry_json(geometry_path);
    check_replayable(g, geometry_path);
    const std::vector<double> at_s = frame_times(g, fps, geometry_path);
    std::error_code ec;
    if (fs::equivalent(fs::path(g.base_dir), to, ec)) throw UsageError("--to is the series folder itself");
    create_output_folder(to.string());

    write_geometry_json((to / "geometry.json").string(), g);  // every planned frame, before any frame
    Progress bar("replay", g.projections.size(), a.flag("quiet"));
    double late_max_s = 0.0;
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < g.projections.size(); ++i) {
        const std::string bytes = read_bytes((fs::path(g.base_dir) / g.projections[i].file).string());
        const auto due = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(at_s[i]));
        std::this_thread::sleep_until(due);
        const fs::path out = to / g.projections[i].file;
        fs::create_directories(out.parent_path(), ec);
        write_atomically(out.string(), [&](const std::string& tmp) {
            std::ofstream f(tmp, std::ios::binary);
            f.write(bytes.data(), std::streamsize(bytes.size()));
            f.flush();
            if (!f) throw OutputError(out.string(), "write failed");
        });
        late_max_s = std::max(late_max_s, std::chrono::duration<double>(Clock::now() - due).count());
        bar.update(i + 1);
    }
    bar.finish();
    const double total_s = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("replay: %zu frames into %s in %.2f s (%.1f frames/s planned), each written at most %.1f ms after its time\n",
                g.projections.size(), to.string().c_str(), total_s,
                at_s.back() > 0.0 ? double(at_s.size() - 1) / at_s.back() : 0.0, 1000.0 * late_max_s);
    return 0;
}

}  // namespace lt
