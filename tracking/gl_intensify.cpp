#define GL_GLEXT_PROTOTYPES
#include "tracking/gl_intensify.h"

#include <GL/glcorearb.h>

#include <stdexcept>

#include "renderer/gl_context.h"

namespace lt {
namespace {
unsigned groups(std::size_t n, unsigned size) { return unsigned((n + size - 1) / size); }
}  // namespace

GlIntensify::GlIntensify(GlContext& ctx) : ctx_(ctx) {
    histeq_prog_ = make_compute_program("histeq.comp.glsl");
    fit_prog_ = make_compute_program("intensity_fit.comp.glsl");
    subtract_prog_ = make_compute_program("subtract.comp.glsl");
    fit_ = make_buffer(4 * sizeof(double));
    ctx_.check("GlIntensify setup");
}

GlBuffer GlIntensify::upload(const ImageF& img) { return make_buffer(img.px.size() * sizeof(float), img.px.data()); }

void GlIntensify::histeq(const GlBuffer& src, const GlBuffer& dst, int n) {
    glProgramUniform1i(histeq_prog_.id(), histeq_prog_.uniform("n"), n);
    histeq_prog_.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, src.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, dst.id());
    glDispatchCompute(groups(std::size_t(n), 256), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("histogram equalisation");
}

void GlIntensify::fit(const GlBuffer& drr, const GlBuffer& proj, int w, int h, const RectI& exclude) {
    const GlProgram& p = fit_prog_;
    glProgramUniform2i(p.id(), p.uniform("size"), w, h);
    glProgramUniform4i(p.id(), p.uniform("exclude"), exclude.x, exclude.y, exclude.empty() ? 0 : exclude.w,
                       exclude.empty() ? 0 : exclude.h);
    p.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, drr.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, proj.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, fit_.id());
    glDispatchCompute(1, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("intensity fit");
}

ImageF GlIntensify::histogram_equalize(const ImageF& img) {
    ImageF out(img.width, img.height);
    if (img.px.empty()) return out;
    const GlBuffer src = upload(img), dst = make_buffer(img.px.size() * sizeof(float));
    histeq(src, dst, int(img.px.size()));
    read_buffer(dst, 0, out.px.size() * sizeof(float), out.px.data());
    return out;
}

IntensityFit GlIntensify::fit_intensity(const ImageF& drr, const ImageF& proj, const RectI& exclude) {
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("fit_intensity: image sizes differ");
    IntensityFit f;
    if (drr.px.empty()) return f;
    const GlBuffer d = upload(drr), p = upload(proj);
    fit(d, p, drr.width, drr.height, exclude);
    double r[4];
    read_buffer(fit_, 0, sizeof r, r);
    f.a = r[0];
    f.b = r[1];
    f.ok = r[2] > 0.5;
    return f;
}

ImageF GlIntensify::histeq_subtract(const ImageF& proj, const ImageF& drr) { return run(proj, drr, true, false, {}); }

ImageF GlIntensify::subtract_linear_fit(const ImageF& proj, const ImageF& drr, const RectI& exclude, bool equalise_first) {
    return run(proj, drr, equalise_first, true, exclude);
}

ImageF GlIntensify::run(const ImageF& proj, const ImageF& drr, bool equalise, bool use_fit, const RectI& exclude) {
    if (drr.width != proj.width || drr.height != proj.height)
        throw std::invalid_argument("intensify: image sizes differ");
    ImageF out(proj.width, proj.height);
    const int n = int(proj.px.size());
    if (n == 0) return out;
    GlBuffer p = upload(proj), d = upload(drr);
    const GlBuffer dst = make_buffer(std::size_t(n) * sizeof(float));
    if (equalise) {
        GlBuffer hp = make_buffer(std::size_t(n) * sizeof(float)), hd = make_buffer(std::size_t(n) * sizeof(float));
        histeq(p, hp, n);
        histeq(d, hd, n);
        p = std::move(hp);
        d = std::move(hd);
    }
    if (use_fit) fit(d, p, proj.width, proj.height, exclude);
    const GlProgram& s = subtract_prog_;
    glProgramUniform1i(s.id(), s.uniform("n"), n);
    glProgramUniform1i(s.id(), s.uniform("use_fit"), use_fit ? 1 : 0);
    s.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, d.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, p.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, fit_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, dst.id());
    glDispatchCompute(groups(std::size_t(n), 256), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("subtraction");
    read_buffer(dst, 0, out.px.size() * sizeof(float), out.px.data());
    return out;
}

}  // namespace lt
