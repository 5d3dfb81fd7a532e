// NCC searches on the GPU (paper, section V): the target goes up once (set_target), its
// summed-area tables are built there, and each search runs the NCC map and the peak search as
// compute passes; only the peak's few numbers come back unless the map is asked for.
// Results follow tracking/ncc.h (flat template / flat windows: CC 0 with a flag, never NaN).
#pragma once
#include <string>
#include <vector>

#include "core/image.h"
#include "renderer/gl_program.h"
#include "renderer/gl_resources.h"
#include "tracking/ncc.h"

namespace lt {

class GlContext;

enum class GlNccStrategy {
    Direct,  // one invocation per candidate position
    Tiled,   // 16x16 candidates per workgroup, target tile and template block in shared memory
    Blend,   // render-to-texture: a quad per template row, summed by additive blending (paper, V)
    Fft,     // correlation by FFT: radix-2 double passes on the target padded to powers of two (<= 2048)
};

// "direct", "tiled", "blend", "fft"; UsageError for another name.
GlNccStrategy parse_gl_ncc_strategy(const std::string& name);
std::string to_string(GlNccStrategy s);

// How the summed-area tables are scanned: one invocation per row/column walking it serially,
// or a parallel scan per row/column (shaders/sat_scan.comp.glsl). Both sum in double.
enum class SatBuild { Serial, ParallelScan };

// How the summed-area tables are built: ours, and the textbook one kept for the test that
// shows why (float32 sums of raw 16-bit-offset data lose the window variance).
enum class SatPrecision { ShiftedDouble, NaiveFloat32 };

class GlNcc {
public:
    explicit GlNcc(GlContext& ctx);

    // Uploads the target and builds its SATs (data shifted by the target's mean).
    void set_target(const ImageF& target);
    // Same, for a target already on the GPU (an SSBO of width*height floats, row-major, e.g.
    // GlDrr::raymarch_to_gpu); `mean` is the shift for the SATs (any value near the image's
    // mean). The buffer is not copied: it must stay alive and unchanged while searching.
    void set_target_gpu(const GlBuffer& target, int width, int height, double mean);
    // How the next set_target builds the SATs (default Serial).
    void set_sat_build(SatBuild b) { sat_build_ = b; }
    int target_width() const { return tw_; }
    int target_height() const { return th_; }

    // NCC of `templ` at the top-left positions `candidates` (clipped so it fits; empty: all).
    // Fills *map_out (cc in double from the GPU's float map, flat flags) when given.
    NccPeak search(const ImageF& templ, const RectI& candidates, double exclusion_px,
                   GlNccStrategy strategy = GlNccStrategy::Direct, NccMap* map_out = nullptr);
    // Same, for a template already on the GPU (templ_w x templ_h floats, row-major).
    NccPeak search_gpu(const GlBuffer& templ, int templ_w, int templ_h, const RectI& candidates, double exclusion_px,
                       GlNccStrategy strategy = GlNccStrategy::Direct, NccMap* map_out = nullptr);

    // Diagnostic for tests: std. deviation of every win_w x win_h window of `img`, from SATs
    // built on the GPU with the given precision (row-major over the (W-w+1) x (H-h+1) positions).
    // ParallelScan exists only in ShiftedDouble precision (UsageError otherwise).
    std::vector<double> window_std(const ImageF& img, int win_w, int win_h, SatPrecision precision,
                                   SatBuild build = SatBuild::Serial);

private:
    void build_sat(const GlBuffer& target, int width, int height, double shift, SatPrecision precision,
                   SatBuild build, GlBuffer& s1, GlBuffer& s2);
    // The blend strategy's numerator into num_tex_ (cand.w x cand.h r32f).
    void blend_numerator(const RectI& cand, int templ_w, int templ_h);
    // The FFT strategy's numerator into templ_spec_ (unscaled inverse transform).
    void fft_numerator(int templ_w, int templ_h);
    void fft2(const GlBuffer& data, bool inverse);
    // search_gpu's steps: the zero-mean template into templ_ with its sums (mean, exact a2, sum,
    // a2 of the stored floats); the CC map of one strategy into map_/flat_; the map read back;
    // the peak found on the GPU.
    struct TemplateSums {
        double mean = 0.0, a2_exact = 0.0, sum = 0.0, a2 = 0.0;
    };
    TemplateSums upload_zero_mean_template(const GlBuffer& templ, int templ_w, int templ_h);
    void dispatch_map(const RectI& cand, int templ_w, int templ_h, GlNccStrategy strategy, const TemplateSums& ts,
                      bool flat_template);
    void read_map(const RectI& cand, bool flat_template, NccMap& m);
    void find_peak_gpu(const RectI& cand, double exclusion_px, NccPeak& peak);
    GlContext& ctx_;
    GlProgram sat_prog_, sat_naive_prog_, std_prog_, std_naive_prog_, direct_prog_, tiled_prog_, peak_prog_, templ_sum_prog_, templ_prog_;
    GlProgram scan_prog_, blend_prog_, finish_tex_prog_, fft_prog_, fft_pack_prog_, fft_mul_prog_, finish_buf_prog_;
    GlBuffer target_spec_, templ_spec_, twiddle_p_, twiddle_q_;  // fft: P x Q complex double grids
    int fft_p_ = 0, fft_q_ = 0;
    bool target_spec_valid_ = false;
    GlBuffer target_, sat1_, sat2_, templ_, map_, flat_, result_, stats_;
    GlTexture target_tex_, num_tex_;  // blend: the target as an r32f texture, the numerator render target
    GlFramebuffer num_fbo_;
    GlVertexArray vao_;
    int num_w_ = 0, num_h_ = 0;
    bool target_tex_valid_ = false;
    SatBuild sat_build_ = SatBuild::Serial;
    std::size_t map_capacity_ = 0, templ_capacity_ = 0;
    unsigned target_id_ = 0;  // target_ or the caller's buffer (set_target_gpu)
    int tw_ = 0, th_ = 0;
    double shift_ = 0.0, total_sq_ = 0.0;
};

}  // namespace lt
