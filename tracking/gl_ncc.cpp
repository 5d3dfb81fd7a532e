#define GL_GLEXT_PROTOTYPES
#include "tracking/gl_ncc.h"

#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.h"
#include "renderer/gl_context.h"

namespace lt {
namespace {

unsigned groups(int n, int size) { return unsigned((n + size - 1) / size); }

}  // namespace

GlNccStrategy parse_gl_ncc_strategy(const std::string& name) {
    if (name == "direct") return GlNccStrategy::Direct;
    if (name == "tiled") return GlNccStrategy::Tiled;
    if (name == "blend") return GlNccStrategy::Blend;
    if (name == "fft") return GlNccStrategy::Fft;
    throw UsageError("unknown GL NCC strategy '" + name + "' (direct, tiled, blend, fft)");
}

std::string to_string(GlNccStrategy s) {
    switch (s) {
        case GlNccStrategy::Direct: return "direct";
        case GlNccStrategy::Tiled: return "tiled";
        case GlNccStrategy::Blend: return "blend";
        case GlNccStrategy::Fft: return "fft";
    }
    return "?";
}

GlNcc::GlNcc(GlContext& ctx) : ctx_(ctx) {
    sat_prog_ = make_compute_program("sat_build.comp.glsl");
    sat_naive_prog_ = make_compute_program("sat_build.comp.glsl", "#define NAIVE_F32\n");
    std_prog_ = make_compute_program("sat_window_std.comp.glsl");
    std_naive_prog_ = make_compute_program("sat_window_std.comp.glsl", "#define NAIVE_F32\n");
    direct_prog_ = make_compute_program("ncc_map.comp.glsl");
    tiled_prog_ = make_compute_program("ncc_map.comp.glsl", "#define TILED\n");
    peak_prog_ = make_compute_program("ncc_peak.comp.glsl");
    scan_prog_ = make_compute_program("sat_scan.comp.glsl");
    blend_prog_ = make_graphics_program("ncc_blend.vert.glsl", "ncc_blend.frag.glsl");
    finish_tex_prog_ = make_compute_program("ncc_map.comp.glsl", "#define NUMERATOR_TEXTURE\n");
    finish_buf_prog_ = make_compute_program("ncc_map.comp.glsl", "#define NUMERATOR_BUFFER\n");
    fft_prog_ = make_compute_program("fft_radix2.comp.glsl");
    fft_pack_prog_ = make_compute_program("fft_ops.comp.glsl", "#define PACK\n");
    fft_mul_prog_ = make_compute_program("fft_ops.comp.glsl");
    unsigned vao = 0;
    glCreateVertexArrays(1, &vao);  // attribute-less: the quads come from gl_VertexID
    vao_ = GlVertexArray::adopt(vao);
    templ_sum_prog_ = make_compute_program("image_sums.comp.glsl", "#define CENTROID\n");
    templ_prog_ = make_compute_program("image_sums.comp.glsl", "#define ZERO_MEAN\n");
    stats_ = make_buffer(4 * sizeof(double));
    result_ = make_buffer(8 * sizeof(double));
    ctx_.check("GlNcc setup");
}

void GlNcc::build_sat(const GlBuffer& target, int width, int height, double shift, SatPrecision precision,
                      SatBuild build, GlBuffer& s1, GlBuffer& s2) {
    if (build == SatBuild::ParallelScan && precision != SatPrecision::ShiftedDouble)
        throw UsageError("GL NCC: the parallel SAT scan sums in double only");
    const std::size_t cells = std::size_t(width + 1) * std::size_t(height + 1);
    const std::size_t bytes = cells * (precision == SatPrecision::ShiftedDouble ? sizeof(double) : sizeof(float));
    s1 = make_buffer(bytes);
    s2 = make_buffer(bytes);
    const bool scan = build == SatBuild::ParallelScan;
    const GlProgram& p = scan ? scan_prog_ : precision == SatPrecision::ShiftedDouble ? sat_prog_ : sat_naive_prog_;
    p.use();
    glProgramUniform2i(p.id(), p.uniform("size"), width, height);
    if (precision == SatPrecision::ShiftedDouble) glProgramUniform1d(p.id(), p.uniform("shift"), shift);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, target.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, s1.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, s2.id());
    glProgramUniform1i(p.id(), p.uniform("phase"), 0);
    glDispatchCompute(scan ? unsigned(height + 1) : groups(height + 1, 64), 1, 1);  // scan: a workgroup per row
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glProgramUniform1i(p.id(), p.uniform("phase"), 1);
    glDispatchCompute(scan ? unsigned(width + 1) : groups(width + 1, 64), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("summed-area tables");
}

void GlNcc::set_target_gpu(const GlBuffer& target, int width, int height, double mean) {
    if (width <= 0 || height <= 0) throw UsageError("GL NCC: empty target");
    target_id_ = target.id();
    tw_ = width;
    th_ = height;
    shift_ = mean;
    target_tex_valid_ = false;
    target_spec_valid_ = false;
    build_sat(target, width, height, shift_, SatPrecision::ShiftedDouble, sat_build_, sat1_, sat2_);
    const std::size_t last = std::size_t(width + 1) * std::size_t(height + 1) - 1;
    read_buffer(sat2_, last * sizeof(double), sizeof(double), &total_sq_);  // one number back
}

void GlNcc::set_target(const ImageF& target) {
    if (target.empty()) throw UsageError("GL NCC: empty target");
    double mean = 0.0;
    for (float v : target.px) mean += v;
    mean /= double(target.px.size());
    target_ = make_buffer(target.px.size() * sizeof(float), target.px.data());
    set_target_gpu(target_, target.width, target.height, mean);
}

NccPeak GlNcc::search(const ImageF& templ, const RectI& candidates, double exclusion_px, GlNccStrategy strategy,
                      NccMap* map_out) {
    if (templ.empty()) {
        if (map_out) *map_out = NccMap{};
        NccPeak none;
        none.second_cc = -1.0;
        return none;
    }
    const GlBuffer t = make_buffer(templ.px.size() * sizeof(float), templ.px.data());
    return search_gpu(t, templ.width, templ.height, candidates, exclusion_px, strategy, map_out);
}

GlNcc::TemplateSums GlNcc::upload_zero_mean_template(const GlBuffer& templ, int templ_w, int templ_h) {
    // Zero-mean template in double, stored as float, on the GPU; its sum and norm from the floats.
    const std::size_t templ_px = std::size_t(templ_w) * std::size_t(templ_h);
    if (templ_px > templ_capacity_) {
        templ_capacity_ = templ_px;
        templ_ = make_buffer(templ_capacity_ * sizeof(float));
    }
    // The template's sum (into stats_), then f' and its statistics (shaders/image_sums.comp.glsl).
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, templ.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, templ_.id());
    for (const GlProgram* p : {&templ_sum_prog_, &templ_prog_})
        glProgramUniform2i(p->id(), p->uniform("a_size"), templ_w, templ_h);
    templ_sum_prog_.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, stats_.id());
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    templ_prog_.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, result_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, stats_.id());
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("NCC template");
    double ts[4] = {0, 0, 0, 0};
    read_buffer(result_, 0, sizeof ts, ts);
    return TemplateSums{ts[0], ts[1], ts[2], ts[3]};
}

void GlNcc::dispatch_map(const RectI& cand, int templ_w, int templ_h, GlNccStrategy strategy, const TemplateSums& ts,
                         bool flat_template) {
    const std::size_t cells = std::size_t(cand.w) * std::size_t(cand.h);
    if (cells > map_capacity_) {
        map_capacity_ = cells;
        map_ = make_buffer(cells * sizeof(float));
        flat_ = make_buffer(cells * sizeof(unsigned));
    }
    if (strategy == GlNccStrategy::Blend && !flat_template) blend_numerator(cand, templ_w, templ_h);
    if (strategy == GlNccStrategy::Fft && !flat_template) fft_numerator(templ_w, templ_h);
    const GlProgram& p = strategy == GlNccStrategy::Tiled   ? tiled_prog_
                         : strategy == GlNccStrategy::Blend ? finish_tex_prog_
                         : strategy == GlNccStrategy::Fft   ? finish_buf_prog_
                                                            : direct_prog_;
    if (strategy == GlNccStrategy::Fft) {
        glProgramUniform1i(p.id(), p.uniform("num_row"), fft_p_);
        glProgramUniform1d(p.id(), p.uniform("num_scale"), 1.0 / (double(fft_p_) * double(fft_q_)));
    }
    glProgramUniform2i(p.id(), p.uniform("tsize"), tw_, th_);
    glProgramUniform2i(p.id(), p.uniform("psize"), templ_w, templ_h);
    glProgramUniform2i(p.id(), p.uniform("cand_origin"), cand.x, cand.y);
    glProgramUniform2i(p.id(), p.uniform("cand_size"), cand.w, cand.h);
    glProgramUniform1d(p.id(), p.uniform("shift"), shift_);
    glProgramUniform1d(p.id(), p.uniform("total_sq"), total_sq_);
    glProgramUniform1d(p.id(), p.uniform("templ_sum"), ts.sum);
    glProgramUniform1d(p.id(), p.uniform("templ_norm"), std::sqrt(ts.a2));
    glProgramUniform1i(p.id(), p.uniform("flat_template"), flat_template ? 1 : 0);
    p.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, target_id_);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, sat1_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, sat2_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, templ_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, map_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, flat_.id());
    if (strategy == GlNccStrategy::Blend) glBindTextureUnit(0, num_tex_.id());
    if (strategy == GlNccStrategy::Fft) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, templ_spec_.id());
    glDispatchCompute(groups(cand.w, 16), groups(cand.h, 16), 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check(("NCC map (" + to_string(strategy) + ")").c_str());
}

void GlNcc::read_map(const RectI& cand, bool flat_template, NccMap& m) {
    const std::size_t cells = std::size_t(cand.w) * std::size_t(cand.h);
    m.width = cand.w;
    m.height = cand.h;
    m.origin_x = cand.x;
    m.origin_y = cand.y;
    m.flat_template = flat_template;
    std::vector<float> ccf(cells);
    std::vector<unsigned> fl(cells);
    read_buffer(map_, 0, cells * sizeof(float), ccf.data());
    read_buffer(flat_, 0, cells * sizeof(unsigned), fl.data());
    m.cc.assign(ccf.begin(), ccf.end());
    m.flat.resize(cells);
    m.flat_windows = 0;
    for (std::size_t i = 0; i < cells; ++i) {
        m.flat[i] = fl[i] ? 1 : 0;
        m.flat_windows += fl[i] ? 1 : 0;
    }
}

void GlNcc::find_peak_gpu(const RectI& cand, double exclusion_px, NccPeak& peak) {
    const GlProgram& q = peak_prog_;
    glProgramUniform2i(q.id(), q.uniform("msize"), cand.w, cand.h);
    glProgramUniform1d(q.id(), q.uniform("exclusion_px"), exclusion_px);
    q.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, map_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, flat_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, result_.id());
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("NCC peak");
    double r[8] = {0};
    read_buffer(result_, 0, sizeof r, r);
    peak.valid = r[0] > 0.5;
    peak.second_cc = r[6];
    if (!peak.valid) return;
    if (r[7] >= 0.0) {
        peak.second_x = cand.x + int(r[7]) % cand.w;
        peak.second_y = cand.y + int(r[7]) / cand.w;
    }
    peak.x = cand.x + int(r[1]);
    peak.y = cand.y + int(r[2]);
    peak.cc = r[3];
    peak.subpixel = glm::dvec2(peak.x + r[4], peak.y + r[5]);
}

NccPeak GlNcc::search_gpu(const GlBuffer& templ, int templ_w, int templ_h, const RectI& candidates, double exclusion_px,
                          GlNccStrategy strategy, NccMap* map_out) {
    NccPeak peak;
    peak.second_cc = -1.0;
    if (map_out) *map_out = NccMap{};
    if (tw_ <= 0 || templ_w <= 0 || templ_h <= 0 || templ_w > tw_ || templ_h > th_) return peak;
    const RectI all{0, 0, tw_ - templ_w + 1, th_ - templ_h + 1};
    const RectI cand = candidates.empty() ? all : candidates.intersect(all);
    if (cand.empty()) return peak;

    const TemplateSums ts = upload_zero_mean_template(templ, templ_w, templ_h);
    const bool flat_template = ncc_is_flat(ts.a2_exact, double(templ_w) * double(templ_h), ts.mean);
    peak.flat_template = flat_template;
    dispatch_map(cand, templ_w, templ_h, strategy, ts, flat_template);
    if (map_out) read_map(cand, flat_template, *map_out);
    if (!flat_template) find_peak_gpu(cand, exclusion_px, peak);
    return peak;
}

void GlNcc::blend_numerator(const RectI& cand, int templ_w, int templ_h) {
    if (!target_tex_valid_) {
        // The target buffer becomes a texture without a round trip (unpack from the SSBO).
        target_tex_ = make_texture_2d(GL_R32F, tw_, th_);
        glBindBuffer(GL_PIXEL_UNPACK_BUFFER, target_id_);
        glTextureSubImage2D(target_tex_.id(), 0, 0, 0, tw_, th_, GL_RED, GL_FLOAT, nullptr);
        glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
        target_tex_valid_ = true;
    }
    if (cand.w != num_w_ || cand.h != num_h_) {
        num_tex_ = make_texture_2d(GL_R32F, cand.w, cand.h);
        num_fbo_ = make_framebuffer(num_tex_, "GL NCC (blend): r32f render target");
        num_w_ = cand.w;
        num_h_ = cand.h;
    }
    const GlProgram& p = blend_prog_;
    glProgramUniform2i(p.id(), p.uniform("psize"), templ_w, templ_h);
    glProgramUniform2i(p.id(), p.uniform("cand_origin"), cand.x, cand.y);
    glProgramUniform1f(p.id(), p.uniform("shift"), float(shift_));
    begin_additive_pass(num_fbo_, cand.w, cand.h);
    p.use();
    glBindTextureUnit(0, target_tex_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, templ_.id());
    glBindVertexArray(vao_.id());
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, templ_h);
    end_additive_pass();
    ctx_.check("NCC numerator (blend)");
}

namespace {

int pow2_at_least(int n) {
    int p = 1;
    while (p < n) p <<= 1;
    return p;
}

// exp(-2 pi i j / n), j < n/2, in double (the shader has no double sin/cos).
GlBuffer twiddles(int n) {
    std::vector<double> t(std::size_t(std::max(1, n / 2)) * 2);
    for (int j = 0; j < n / 2; ++j) {
        const double a = -2.0 * 3.14159265358979323846 * double(j) / double(n);
        t[2 * std::size_t(j)] = std::cos(a);
        t[2 * std::size_t(j) + 1] = std::sin(a);
    }
    return make_buffer(t.size() * sizeof(double), t.data());
}

int log2_of(int p) {
    int l = 0;
    while ((1 << l) < p) ++l;
    return l;
}

}  // namespace

void GlNcc::fft2(const GlBuffer& data, bool inverse) {
    const GlProgram& p = fft_prog_;
    p.use();
    glProgramUniform1i(p.id(), p.uniform("inverse"), inverse ? 1 : 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, data.id());
    // Rows (length P, Q of them), then columns (length Q, P of them).
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, twiddle_p_.id());
    glProgramUniform1i(p.id(), p.uniform("log2n"), log2_of(fft_p_));
    glProgramUniform1i(p.id(), p.uniform("stride"), 1);
    glProgramUniform1i(p.id(), p.uniform("line_stride"), fft_p_);
    glDispatchCompute(unsigned(fft_q_), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, twiddle_q_.id());
    glProgramUniform1i(p.id(), p.uniform("log2n"), log2_of(fft_q_));
    glProgramUniform1i(p.id(), p.uniform("stride"), fft_p_);
    glProgramUniform1i(p.id(), p.uniform("line_stride"), 1);
    glDispatchCompute(unsigned(fft_p_), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

void GlNcc::fft_numerator(int templ_w, int templ_h) {
    // Circular correlation on P >= W, Q >= H: at every valid top-left position x + s < W <= P,
    // so no wrapped term reaches the map.
    const int P = pow2_at_least(tw_), Q = pow2_at_least(th_);
    if (P > 2048 || Q > 2048)
        throw UsageError("GL NCC (fft): target " + std::to_string(tw_) + "x" + std::to_string(th_) +
                         " is over the 2048-point transform this pass supports");
    const std::size_t bytes = std::size_t(P) * std::size_t(Q) * 2 * sizeof(double);
    // The shift the map pass subtracts back (float(shift), as the other strategies).
    const double shift = double(float(shift_));
    auto pack = [&](unsigned src, int w, int h, double sh, const GlBuffer& dst) {
        const GlProgram& k = fft_pack_prog_;
        glProgramUniform2i(k.id(), k.uniform("src_size"), w, h);
        glProgramUniform2i(k.id(), k.uniform("padded"), P, Q);
        glProgramUniform1d(k.id(), k.uniform("shift"), sh);
        k.use();
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, src);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, dst.id());
        glDispatchCompute(groups(P, 16), groups(Q, 16), 1);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    };
    if (P != fft_p_ || Q != fft_q_) {
        fft_p_ = P;
        fft_q_ = Q;
        target_spec_ = make_buffer(bytes);
        templ_spec_ = make_buffer(bytes);
        twiddle_p_ = twiddles(P);
        twiddle_q_ = twiddles(Q);
        target_spec_valid_ = false;
    }
    if (!target_spec_valid_) {  // once per target
        pack(target_id_, tw_, th_, shift, target_spec_);
        fft2(target_spec_, false);
        target_spec_valid_ = true;
    }
    pack(templ_.id(), templ_w, templ_h, 0.0, templ_spec_);
    fft2(templ_spec_, false);
    const GlProgram& m = fft_mul_prog_;
    glProgramUniform2i(m.id(), m.uniform("padded"), P, Q);
    m.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, templ_spec_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, target_spec_.id());
    glDispatchCompute(groups(P, 16), groups(Q, 16), 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    fft2(templ_spec_, true);
    ctx_.check("NCC numerator (fft)");
}

std::vector<double> GlNcc::window_std(const ImageF& img, int win_w, int win_h, SatPrecision precision,
                                      SatBuild build) {
    if (img.empty() || win_w < 1 || win_h < 1 || win_w > img.width || win_h > img.height)
        throw UsageError("window_std: window does not fit the image");
    double mean = 0.0;
    for (float v : img.px) mean += v;
    mean /= double(img.px.size());
    GlBuffer src = make_buffer(img.px.size() * sizeof(float), img.px.data());
    GlBuffer s1, s2;
    build_sat(src, img.width, img.height, mean, precision, build, s1, s2);
    const int cw = img.width - win_w + 1, ch = img.height - win_h + 1;
    GlBuffer out = make_buffer(std::size_t(cw) * std::size_t(ch) * sizeof(double));
    const GlProgram& p = precision == SatPrecision::ShiftedDouble ? std_prog_ : std_naive_prog_;
    glProgramUniform2i(p.id(), p.uniform("size"), img.width, img.height);
    glProgramUniform2i(p.id(), p.uniform("win"), win_w, win_h);
    glProgramUniform2i(p.id(), p.uniform("count"), cw, ch);
    p.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, s1.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, s2.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, out.id());
    glDispatchCompute(groups(cw, 16), groups(ch, 16), 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("window std from SAT");
    std::vector<double> r(std::size_t(cw) * std::size_t(ch));
    read_buffer(out, 0, r.size() * sizeof(double), r.data());
    return r;
}

}  // namespace lt
