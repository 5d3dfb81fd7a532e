#define GL_GLEXT_PROTOTYPES
#include "tracking/gl_image_ops.h"

#include <GL/glcorearb.h>

#include "renderer/gl_context.h"

namespace lt {
namespace {

unsigned groups(int n, int size) { return unsigned((n + size - 1) / size); }

void set_model(const GlProgram& p, const IntensityModel& m) {
    glProgramUniform1dv(p.id(), p.uniform("model"), 5, m.c);
    glProgramUniform1d(p.id(), p.uniform("centre_x"), m.cx);
    glProgramUniform1d(p.id(), p.uniform("centre_y"), m.cy);
}

void set_rect(const GlProgram& p, const char* name, const RectI& r) {
    glProgramUniform4i(p.id(), p.uniform(name), r.x, r.y, r.w, r.h);
}

constexpr int kResultDoubles = 40;

}  // namespace

GlImageOps::GlImageOps(GlContext& ctx) : ctx_(ctx) {
    crop_prog_ = make_compute_program("image_ops.comp.glsl", "#define CROP_BILINEAR\n");
    down_prog_ = make_compute_program("image_ops.comp.glsl", "#define DOWNSAMPLE2\n");
    subtract_prog_ = make_compute_program("image_ops.comp.glsl", "#define SUBTRACT_MODEL\n");
    histeq_prog_ = make_compute_program("histeq.comp.glsl");
    centroid_prog_ = make_compute_program("image_sums.comp.glsl", "#define CENTROID\n");
    structure_prog_ = make_compute_program("image_sums.comp.glsl", "#define STRUCTURE\n");
    intensity_stats_prog_ = make_compute_program("image_sums.comp.glsl", "#define INTENSITY_STATS\n");
    intensity_prog_ = make_compute_program("image_sums.comp.glsl", "#define INTENSITY\n");
    stats_ = make_buffer(kResultDoubles * sizeof(double));
    alignment_prog_ = make_compute_program("image_sums.comp.glsl", "#define ALIGNMENT\n");
    result_ = make_buffer(kResultDoubles * sizeof(double));
    ctx_.check("GL image operations: setup");
}

void GlImageOps::run_pixels(const GlProgram& p, int w, int h, const char* what) {
    glProgramUniform2i(p.id(), p.uniform("out_size"), w, h);
    p.use();
    glDispatchCompute(groups(w, 16), groups(h, 16), 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check(what);
}

void GlImageOps::run_sums(const GlProgram& p, const char* what, double* out, int count) {
    p.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, result_.id());
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check(what);
    read_buffer(result_, 0, std::size_t(count) * sizeof(double), out);
}

void GlImageOps::crop_bilinear(const GlBuffer& src, int sw, int sh, double x0, double y0, int w, int h,
                               const GlBuffer& dst) {
    if (w <= 0 || h <= 0) return;
    const GlProgram& p = crop_prog_;
    glProgramUniform2i(p.id(), p.uniform("src_size"), sw, sh);
    glProgramUniform1d(p.id(), p.uniform("x0"), x0);
    glProgramUniform1d(p.id(), p.uniform("y0"), y0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, src.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, dst.id());
    run_pixels(p, w, h, "crop (bilinear)");
}

void GlImageOps::downsample2(const GlBuffer& src, int sw, int sh, const GlBuffer& dst) {
    if (sw / 2 <= 0 || sh / 2 <= 0) return;
    const GlProgram& p = down_prog_;
    glProgramUniform2i(p.id(), p.uniform("src_size"), sw, sh);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, src.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, dst.id());
    run_pixels(p, sw / 2, sh / 2, "downsample 2x2");
}

void GlImageOps::histogram_equalize(const GlBuffer& src, int n, const GlBuffer& dst) {
    if (n <= 0) return;
    glProgramUniform1i(histeq_prog_.id(), histeq_prog_.uniform("n"), n);
    histeq_prog_.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, src.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, dst.id());
    glDispatchCompute(groups(n, 256), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("histogram equalisation");
}

void GlImageOps::subtract_model(const GlBuffer& proj, const GlBuffer& drr, int w, int h, const IntensityModel& m,
                                const GlBuffer& dst) {
    if (w <= 0 || h <= 0) return;
    const GlProgram& p = subtract_prog_;
    glProgramUniform2i(p.id(), p.uniform("src_size"), w, h);
    set_model(p, m);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, proj.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, drr.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, dst.id());
    run_pixels(p, w, h, "subtract intensity model");
}

CentroidSums GlImageOps::centroid_sums(const GlBuffer& img, int w, int h) {
    const GlProgram& p = centroid_prog_;
    glProgramUniform2i(p.id(), p.uniform("a_size"), w, h);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, img.id());
    double r[3];
    run_sums(p, "centroid sums", r, 3);
    return CentroidSums{r[0], r[1], r[2]};
}

StructureSums GlImageOps::structure_sums(const GlBuffer& img, int w, int h, const RectI& rect) {
    const GlProgram& p = structure_prog_;
    glProgramUniform2i(p.id(), p.uniform("a_size"), w, h);
    set_rect(p, "rect", rect);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, img.id());
    double r[4];
    run_sums(p, "structure tensor sums", r, 4);
    return StructureSums{r[0], r[1], r[2], r[3]};
}

IntensitySums GlImageOps::intensity_sums(const GlBuffer& drr, const GlBuffer& proj, int w, int h, const RectI& exclude) {
    IntensitySums s;
    s.width = w;
    s.height = h;
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, drr.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, proj.id());
    // Two dispatches for the statistics (the mean goes through stats_), then the normal equations.
    const GlProgram& st = intensity_stats_prog_;
    glProgramUniform2i(st.id(), st.uniform("a_size"), w, h);
    glProgramUniform2i(st.id(), st.uniform("b_size"), w, h);
    set_rect(st, "exclude", exclude);
    st.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, stats_.id());
    glProgramUniform1i(st.id(), st.uniform("phase"), 0);
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, stats_.id());
    glProgramUniform1i(st.id(), st.uniform("phase"), 1);
    double r[20];
    run_sums(st, "intensity statistics", r, 5);  // phase 1 writes result_, reading stats_
    s.n = r[0];
    s.mean = r[1];
    s.sd = r[2];
    s.flat = r[3] != 0.0;
    s.B[0] = r[4];
    if (s.flat) return s;
    const GlProgram& p = intensity_prog_;
    glProgramUniform2i(p.id(), p.uniform("a_size"), w, h);
    glProgramUniform2i(p.id(), p.uniform("b_size"), w, h);
    set_rect(p, "exclude", exclude);
    glCopyNamedBufferSubData(result_.id(), stats_.id(), 0, 0, 5 * sizeof(double));  // n, mean, sd, flat
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, stats_.id());
    run_sums(p, "intensity model sums", r, 20);
    int k = 0;
    for (int i = 0; i < 5; ++i)
        for (int j = i; j < 5; ++j) {
            s.A[i][j] = s.A[j][i] = r[k];
            ++k;
        }
    for (int i = 0; i < 5; ++i) s.B[i] = r[15 + i];
    return s;
}

AlignmentSums GlImageOps::alignment_sums(const GlBuffer& big, const GlBuffer& drr, int w, int h, const IntensityModel& m,
                                         const RectI& exclude) {
    const GlProgram& p = alignment_prog_;
    glProgramUniform2i(p.id(), p.uniform("a_size"), w + 2, h + 2);
    glProgramUniform2i(p.id(), p.uniform("b_size"), w, h);
    set_rect(p, "exclude", exclude);
    set_model(p, m);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, big.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, drr.id());
    double r[5];
    run_sums(p, "alignment sums", r, 5);
    return AlignmentSums{r[0], r[1], r[2], r[3], r[4]};
}

}  // namespace lt
