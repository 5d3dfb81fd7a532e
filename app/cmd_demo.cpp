// `lungtrack demo`: the main job on the built-in phantom — simulate a CBCT scan of the digital
// thorax phantom, track the tumour through it, score against the ground truth, write a report.
#include <cstdio>
#include <filesystem>

#include "app/args.h"
#include "app/commands.h"
#include "app/results_inputs.h"
#include "core/errors.h"

namespace lt {

namespace fs = std::filesystem;

int cmd_demo(const CommandArgs& argv) {
    const Args args(argv, {"out", "preset", "backend"}, {"fresh"});
    const std::string out = args.str_or("out", "lungtrack-demo");
    const std::string preset = args.str_or("preset", "clinical");
    if (preset != "small" && preset != "clinical") throw UsageError("--preset must be small or clinical");
    const std::string backend = args.str_or("backend", "cpu");
    const std::string phantom = (fs::path(out) / ("phantom-" + preset)).string();
    const std::string results = (fs::path(out) / ("track-" + preset)).string();

    // The phantom is deterministic: reuse it unless asked for a fresh one.
    if (args.flag("fresh") || !fs::exists(fs::path(phantom) / "geometry.json")) {
        std::printf("demo: simulating the %s phantom scan into %s\n", preset.c_str(), phantom.c_str());
        const int rc = cmd_synth({"--out", phantom, "--preset", preset});
        if (rc != 0) return rc;
    } else {
        std::printf("demo: reusing the phantom scan in %s (--fresh to regenerate)\n", phantom.c_str());
    }
    std::printf("demo: tracking the tumour (%s backend) into %s\n", backend.c_str(), results.c_str());
    const int rc = cmd_track({"--ct", phantom + "/ct.mha", "--tumor", phantom + "/tumor.mha", "--geometry",
                              phantom + "/geometry.json", "--groundtruth", phantom + "/groundtruth.csv", "--out",
                              results, "--backend", backend, "--report"});
    if (rc != 0) return rc;
    // The results remember their inputs: the view needs only the folder (quoted for a shell).
    const std::string abs = fs::absolute(results).lexically_normal().string();
    std::printf("demo: done. Results: %s/track.csv, %s/summary.json, QA report %s/report/report.pdf\n", results.c_str(),
                results.c_str(), results.c_str());
    std::printf("demo: to inspect them in the workstation: %s\n", command_line("view", {"--results", abs}).c_str());
    return 0;
}

}  // namespace lt
