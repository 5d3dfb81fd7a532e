#define GL_GLEXT_PROTOTYPES
#include "renderer/gl_drr.h"

#include <stdexcept>

#include <GL/glcorearb.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.h"
#include "renderer/gl_context.h"

namespace lt {

GlVolume::GlVolume(const MuVolume& vol) {
    if (!vol.built()) throw std::logic_error("GL upload of an attenuation volume that was not built");
    grid_ = vol.mu.grid;
    nz_min = vol.nz_min;
    nz_max = vol.nz_max;
    empty_ = vol.empty();
    if (empty_) return;
    // The non-zero box grown by one voxel: all the trilinear interpolant can see.
    for (int a = 0; a < 3; ++a) {
        tex_origin[a] = std::max(0, nz_min[a] - 1);
        tex_size[a] = std::min(grid_.size[a] - 1, nz_max[a] + 1) - tex_origin[a] + 1;
    }
    std::vector<float> box(std::size_t(tex_size[0]) * std::size_t(tex_size[1]) * std::size_t(tex_size[2]));
    std::size_t o = 0;
    for (int k = 0; k < tex_size[2]; ++k)
        for (int j = 0; j < tex_size[1]; ++j) {
            const float* row = vol.voxel(tex_origin[0], tex_origin[1] + j, tex_origin[2] + k);
            std::copy(row, row + tex_size[0], box.begin() + std::ptrdiff_t(o));
            o += std::size_t(tex_size[0]);
        }
    texture = make_texture_3d_r32f(tex_size[0], tex_size[1], tex_size[2], box.data());
}

namespace {

void set3(const GlProgram& p, const char* name, const glm::dvec3& v) {
    glProgramUniform3f(p.id(), p.uniform(name), float(v.x), float(v.y), float(v.z));
}
void set3i(const GlProgram& p, const char* name, const std::array<int, 3>& v) {
    glProgramUniform3i(p.id(), p.uniform(name), v[0], v[1], v[2]);
}

RectI checked_roi(const ViewGeometry& view, const RectI& roi) { return checked_drr_roi(view, roi, "GL DRR"); }

unsigned groups(int n, int size) { return unsigned((n + size - 1) / size); }

// Index space -> clip space of a ROI viewport: the cone-beam projection of the view.
// For X in world, d = X - S: column c = ((D/pu)·(d·û) + cu·(d·n̂)) / (d·n̂), with D the
// source-detector distance and cu the column of the foot of the source; same for rows.
glm::dmat4 index_to_clip(const GridGeometry& grid, const ViewGeometry& view, const RectI& roi) {
    glm::dvec3 n = glm::cross(view.u_axis, view.v_axis);
    const glm::dvec3 to_det = view.detector_centre_mm - view.source_mm;
    if (glm::dot(n, to_det) < 0.0) n = -n;
    const double D = glm::dot(to_det, n);
    const double cu = (view.cols - 1) * 0.5 - glm::dot(to_det, view.u_axis) / view.pixel_u_mm;
    const double cv = (view.rows - 1) * 0.5 - glm::dot(to_det, view.v_axis) / view.pixel_v_mm;
    const glm::dvec3 S = view.source_mm;
    // Rows as (a, b): value = a·X + b.
    struct Row {
        glm::dvec3 a;
        double b;
    };
    auto row_of = [&](const glm::dvec3& axis) { return Row{axis, -glm::dot(axis, S)}; };
    const Row rw = row_of(n), ru = row_of(view.u_axis), rv = row_of(view.v_axis);
    auto comb = [](const Row& x, double sx, const Row& y, double sy) { return Row{x.a * sx + y.a * sy, x.b * sx + y.b * sy}; };
    // Window x of pixel centre c is c - roi.x + 0.5; NDC = 2·win/W - 1.
    Row rx = comb(comb(ru, D / view.pixel_u_mm, rw, cu + 0.5 - roi.x), 2.0 / roi.w, rw, -1.0);
    Row ry = comb(comb(rv, D / view.pixel_v_mm, rw, cv + 0.5 - roi.y), 2.0 / roi.h, rw, -1.0);
    glm::dmat4 world_to_clip(0.0);  // column-major: m[col][row]
    const Row rows[4] = {rx, ry, Row{glm::dvec3(0.0), 0.0}, rw};
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 3; ++c) world_to_clip[c][r] = rows[r].a[c];
        world_to_clip[3][r] = rows[r].b;
    }
    glm::dmat4 idx_to_world(1.0);
    const glm::dmat3 ds = grid.direction * glm::dmat3(glm::dvec3(grid.spacing_mm.x, 0, 0),
                                                      glm::dvec3(0, grid.spacing_mm.y, 0),
                                                      glm::dvec3(0, 0, grid.spacing_mm.z));
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) idx_to_world[c][r] = ds[c][r];
    idx_to_world[3] = glm::dvec4(grid.origin_mm, 1.0);
    return world_to_clip * idx_to_world;
}

// The per-pixel ray set of the exact, ray-march and slice-adjustment passes (the same uniforms in each).
void set_view_uniforms(const GlProgram& p, const ViewInIndex& v, const RectI& roi) {
    glProgramUniform2i(p.id(), p.uniform("roi_size"), roi.w, roi.h);
    set3(p, "src_i", v.src_i);
    set3(p, "p00_i", v.p00_i);
    set3(p, "du_i", v.du_i);
    set3(p, "dv_i", v.dv_i);
    set3(p, "rel00_w", v.rel00_w);
    set3(p, "du_w", v.du_w);
    set3(p, "dv_w", v.dv_w);
}

// The uniforms and texture of shaders/drr_volume.glsl.
void set_volume_uniforms(const GlProgram& p, const GlVolume& vol) {
    set3i(p, "vol_size", vol.grid().size);
    set3i(p, "tex_origin", vol.tex_origin);
    set3i(p, "tex_size", vol.tex_size);
    glBindTextureUnit(0, vol.texture.id());
}

// The ROI-sized image in `buf` (a pass's output), back on the host.
ImageF read_roi(const GlBuffer& buf, const RectI& roi) {
    ImageF out(roi.w, roi.h, 0.0f);
    if (!out.px.empty()) read_buffer(buf, 0, out.px.size() * sizeof(float), out.px.data());
    return out;
}

}  // namespace

GlDrr::GlDrr(GlContext& ctx) : ctx_(ctx) {
    raymarch_prog_ = make_compute_program("drr_raymarch.comp.glsl");
    exact_prog_ = make_compute_program("drr_exact.comp.glsl");
    slices_prog_ = make_graphics_program("drr_slices.vert.glsl", "drr_slices.frag.glsl");
    adjust_prog_ = make_compute_program("drr_adjust.comp.glsl");
    glCreateVertexArrays(1, &vao_);  // attribute-less: quads come from gl_VertexID
    ctx_.check("GlDrr setup");
}

GlDrr::~GlDrr() {
    if (vao_) glDeleteVertexArrays(1, &vao_);
}

void GlDrr::ensure_out(std::size_t floats) {
    if (floats <= out_floats_ && out_) return;
    out_floats_ = std::max<std::size_t>(floats, 1);
    out_ = make_buffer(out_floats_ * sizeof(float));
}

const GlBuffer& GlDrr::zero_out() {
    const float zero = 0.0f;
    glClearNamedBufferData(out_.id(), GL_R32F, GL_RED, GL_FLOAT, &zero);
    return out_;
}

const GlBuffer& GlDrr::raymarch_to_gpu(const GlVolume& vol, const ViewGeometry& view, const GlRaymarchOptions& opts) {
    check_source_outside(vol.grid(), view);
    const RectI roi = checked_roi(view, opts.roi);
    check_drr_step(opts.step_vox);
    const std::size_t n = std::size_t(roi.w) * std::size_t(roi.h);
    ensure_out(n);
    if (vol.empty() || n == 0) return zero_out();
    const GridGeometry& g = vol.grid();
    const ViewInIndex v = view_in_index(g, view, roi.x, roi.y);
    const GlProgram& p = raymarch_prog_;
    set_view_uniforms(p, v, roi);
    const IndexBox clip = trilinear_clip_box(g.size, vol.nz_min, vol.nz_max);
    set3(p, "clip_lo", clip.lo);
    set3(p, "clip_hi", clip.hi);
    set_volume_uniforms(p, vol);
    glProgramUniform1f(p.id(), p.uniform("step_mm"), float(opts.step_vox * min_spacing_mm(g)));
    p.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, out_.id());
    glDispatchCompute(groups(roi.w, 16), groups(roi.h, 16), 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("DRR ray march");
    return out_;
}

ImageF GlDrr::raymarch(const GlVolume& vol, const ViewGeometry& view, const GlRaymarchOptions& opts) {
    return read_roi(raymarch_to_gpu(vol, view, opts), checked_roi(view, opts.roi));
}

const GlBuffer& GlDrr::render_to_gpu(const GlVolume& vol, const ViewGeometry& view, const DrrOptions& opts) {
    if (opts.method == DrrMethod::Exact) return exact_to_gpu(vol, view, opts.roi);
    if (opts.method == DrrMethod::Slices) return slices_to_gpu(vol, view, opts.roi);
    GlRaymarchOptions o;
    o.step_vox = opts.step_vox;
    o.roi = opts.roi;
    return raymarch_to_gpu(vol, view, o);
}

ImageF GlDrr::render(const GlVolume& vol, const ViewGeometry& view, const DrrOptions& opts) {
    return read_roi(render_to_gpu(vol, view, opts), checked_roi(view, opts.roi));
}

const GlBuffer& GlDrr::exact_to_gpu(const GlVolume& vol, const ViewGeometry& view, const RectI& roi_in) {
    check_source_outside(vol.grid(), view);
    const RectI roi = checked_roi(view, roi_in);
    const std::size_t n = std::size_t(roi.w) * std::size_t(roi.h);
    ensure_out(n);
    if (vol.empty() || n == 0) return zero_out();
    const ViewInIndex v = view_in_index(vol.grid(), view, roi.x, roi.y);
    const GlProgram& p = exact_prog_;
    set_view_uniforms(p, v, roi);
    set3i(p, "nz_min", vol.nz_min);
    set3i(p, "nz_max", vol.nz_max);
    set_volume_uniforms(p, vol);
    p.use();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, out_.id());
    glDispatchCompute(groups(roi.w, 16), groups(roi.h, 16), 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("DRR exact path");
    return out_;
}

ImageF GlDrr::exact(const GlVolume& vol, const ViewGeometry& view, const RectI& roi_in) {
    return read_roi(exact_to_gpu(vol, view, roi_in), checked_roi(view, roi_in));
}

const GlBuffer& GlDrr::slices_to_gpu(const GlVolume& vol, const ViewGeometry& view, const RectI& roi_in,
                                      SliceSplit split) {
    check_source_outside(vol.grid(), view);
    const RectI roi = checked_roi(view, roi_in);
    const std::size_t n = std::size_t(roi.w) * std::size_t(roi.h);
    const GridGeometry& g = vol.grid();
    // The two quad sets are the i- and j-planes: rays never run along both only when the
    // orbit (about z) is perpendicular to them.
    if (!(std::abs(g.direction[2].z) > 0.999))
        throw UsageError("slice DRR: the volume's k axis must be along the orbit axis (z) for two-directional rendering");
    ensure_out(n);
    if (vol.empty() || n == 0) return zero_out();

    if (!slice_fbo_ || accum_w_ < roi.w || accum_h_ < roi.h) {
        accum_w_ = std::max(accum_w_, roi.w);
        accum_h_ = std::max(accum_h_, roi.h);
        slice_accum_ = make_texture_2d(GL_RG32F, accum_w_, accum_h_);
        slice_fbo_ = make_framebuffer(slice_accum_, "slice DRR: RG32F accumulation");
    }

    // 1. Both quad sets, additively blended; each fragment keeps only its set's rays.
    const GlProgram& p = slices_prog_;
    const glm::dmat4 m = index_to_clip(g, view, roi);
    float mf[16];
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) mf[c * 4 + r] = float(m[c][r]);
    glProgramUniformMatrix4fv(p.id(), p.uniform("index_to_clip"), 1, GL_FALSE, mf);
    glProgramUniform2i(p.id(), p.uniform("planes"), vol.tex_size[0], vol.tex_size[1]);
    set_volume_uniforms(p, vol);
    glProgramUniform2i(p.id(), p.uniform("roi_origin"), roi.x, roi.y);
    glProgramUniform1i(p.id(), p.uniform("split_at_edge"), split == SliceSplit::VolumeEdge ? 1 : 0);
    const ViewInIndex vd = view_in_index(g, view, 0, 0);
    set3(p, "src_i", vd.src_i);
    set3(p, "p00_i", vd.p00_i);
    set3(p, "du_i", vd.du_i);
    set3(p, "dv_i", vd.dv_i);

    begin_additive_pass(slice_fbo_, roi.w, roi.h);
    p.use();
    glBindVertexArray(vao_);
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, vol.tex_size[0] + vol.tex_size[1]);
    end_additive_pass();
    ctx_.check("slice DRR: quad sets");

    // 2. Integral-length adjustment into a float buffer.
    const GlProgram& a = adjust_prog_;
    const ViewInIndex v = view_in_index(g, view, roi.x, roi.y);
    set_view_uniforms(a, v, roi);
    a.use();
    glBindTextureUnit(0, slice_accum_.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, out_.id());
    glDispatchCompute(groups(roi.w, 16), groups(roi.h, 16), 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    ctx_.check("slice DRR: integral adjustment");
    return out_;
}

ImageF GlDrr::slices(const GlVolume& vol, const ViewGeometry& view, const RectI& roi_in, SliceSplit split) {
    return read_roi(slices_to_gpu(vol, view, roi_in, split), checked_roi(view, roi_in));
}

}  // namespace lt
