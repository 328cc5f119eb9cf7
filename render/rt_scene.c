/* rt_scene: geometry, materials and textures of one renderable scene.
 *
 * Meshes become Embree triangle geometries, strands Embree curve geometries (one per
 * rt_scene_add_curves call, one Embree primitive per cubic segment). Everything handed in is
 * copied, so the caller's model data can be freed or reused for the next sample at once.
 * For a sequence of samples with the same topology, rt_scene_update_mesh rewrites the vertex
 * buffer in place and the next commit refits instead of rebuilding (Embree keeps the BVH
 * topology of geometries whose buffers were only updated, when the scene is DYNAMIC). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rt_bsdf.h"
#include "rt_internal.h"

/* ---- textures ---- */

rt_texture *rt_texture_new(int w, int h, int channels, const float *data, enum rt_wrap wrap,
                           int flip_v, sp_err *err)
{
    if (w <= 0 || h <= 0 || channels < 1 || channels > 4 || !data) {
        sp_err_set(err, "rt_texture_new: need data of w, h >= 1 and 1..4 channels (got %dx%dx%d%s)",
                   w, h, channels, data ? "" : ", no data");
        return NULL;
    }
    rt_texture *t = calloc(1, sizeof *t);
    size_t row = (size_t)w * (size_t)channels;
    if (t) t->data = malloc(row * (size_t)h * sizeof(float));
    if (!t || !t->data) {
        free(t);
        sp_err_set(err, "rt_texture_new: out of memory (%dx%dx%d)", w, h, channels);
        return NULL;
    }
    for (int y = 0; y < h; y++) {
        int src = flip_v ? h - 1 - y : y;
        memcpy(t->data + (size_t)y * row, data + (size_t)src * row, row * sizeof(float));
    }
    t->w = w;
    t->h = h;
    t->c = channels;
    t->wrap = wrap;
    t->refs = 1;
    return t;
}

void rt_texture_free(rt_texture *t)
{
    if (!t || --t->refs > 0) return;
    free(t->data);
    free(t);
}

static int tex_coord(int i, int n, int wrap)
{
    if (i >= 0 && i < n) return i; /* the usual case: no integer division */
    if (wrap == RT_WRAP_REPEAT) {
        i %= n;
        return i < 0 ? i + n : i;
    }
    return i < 0 ? 0 : (i >= n ? n - 1 : i);
}

void rt_texture_sample(const rt_texture *t, float u, float v, float *out)
{
    float x = u * (float)t->w - 0.5f, y = v * (float)t->h - 0.5f;
    if (!(x > -1e7f && x < 1e7f)) x = 0;
    if (!(y > -1e7f && y < 1e7f)) y = 0;
    float fx = floorf(x), fy = floorf(y);
    float ax = x - fx, ay = y - fy;
    int x0 = tex_coord((int)fx, t->w, t->wrap), x1 = tex_coord((int)fx + 1, t->w, t->wrap);
    int y0 = tex_coord((int)fy, t->h, t->wrap), y1 = tex_coord((int)fy + 1, t->h, t->wrap);
    const float *p00 = t->data + ((size_t)y0 * (size_t)t->w + (size_t)x0) * (size_t)t->c;
    const float *p10 = t->data + ((size_t)y0 * (size_t)t->w + (size_t)x1) * (size_t)t->c;
    const float *p01 = t->data + ((size_t)y1 * (size_t)t->w + (size_t)x0) * (size_t)t->c;
    const float *p11 = t->data + ((size_t)y1 * (size_t)t->w + (size_t)x1) * (size_t)t->c;
    for (int c = 0; c < t->c; c++)
        out[c] = (1 - ay) * ((1 - ax) * p00[c] + ax * p10[c]) + ay * ((1 - ax) * p01[c] + ax * p11[c]);
}

/* ---- materials ---- */

rt_material rt_material_default(enum rt_material_type type)
{
    rt_material m;
    memset(&m, 0, sizeof m);
    m.type = type;
    for (int c = 0; c < 3; c++) {
        m.albedo[c] = 0.8f;
        m.grazing_tint[c] = 1.0f;
    }
    m.roughness = 0.5f;
    m.roughness2 = 0.5f;
    m.specular = 1.0f;
    m.ior = 1.45f;
    m.normal_strength = 1.0f;
    m.eumelanin = 1.0f;
    m.pheomelanin = 0.1f;
    m.hair_roughness = 0.3f;
    m.hair_azimuthal_roughness = 0.3f;
    m.cuticle_tilt_deg = 2.0f;
    switch (type) {
    case RT_MAT_LAYERED: m.roughness = 0.3f; break;
    case RT_MAT_DIELECTRIC:
        m.ior = 1.376f;
        m.roughness = 0.0f;
        m.flags = RT_MATF_AOV_TRANSPARENT;
        break;
    default: break;
    }
    return m;
}

static void mat_release(rt_material *m)
{
    rt_texture_free(m->albedo_tex);
    rt_texture_free(m->normal_tex);
    rt_texture_free(m->roughness_tex);
}

int rt_scene_add_material(rt_scene *s, const rt_material *mat, sp_err *err)
{
    if (!mat || (unsigned)mat->type >= RT_MAT_TYPE_COUNT)
        return sp_err_set(err, "rt_scene_add_material: unknown material type");
    if (mat->type == RT_MAT_DIELECTRIC && !(mat->ior > 0.0f))
        return sp_err_set(err, "rt_scene_add_material: dielectric needs ior > 0 (got %g)",
                          (double)mat->ior);
    if (s->nmats == s->capmats) {
        int cap = s->capmats ? 2 * s->capmats : 16;
        rt_material *n = realloc(s->mats, (size_t)cap * sizeof *n);
        if (!n) return sp_err_set(err, "rt_scene_add_material: out of memory");
        s->mats = n;
        rt_mat_cache *mc = realloc(s->mcache, (size_t)cap * sizeof *mc);
        if (!mc) return sp_err_set(err, "rt_scene_add_material: out of memory");
        s->mcache = mc;
        s->capmats = cap;
    }
    rt_material m = *mat;
    if (m.albedo_tex) m.albedo_tex->refs++;
    if (m.normal_tex) m.normal_tex->refs++;
    if (m.roughness_tex) m.roughness_tex->refs++;
    s->mats[s->nmats] = m;
    rt_mat_cache *mc = &s->mcache[s->nmats];
    memset(mc, 0, sizeof *mc);
    if (m.type == RT_MAT_HAIR) {
        rt_hair_params hp;
        rt_hair_params_from_melanin(m.eumelanin, m.pheomelanin, &hp);
        sp_v3 mesh_alb = rt_hair_albedo(&hp); /* on meshes: the melanin's default roughness */
        if (m.hair_roughness > 0) hp.beta_m = m.hair_roughness;
        if (m.hair_azimuthal_roughness > 0) hp.beta_n = m.hair_azimuthal_roughness;
        hp.alpha = m.cuticle_tilt_deg;
        rt_hair_prepare(&hp, &mc->hair);
        mc->hair_params = hp;
        sp_v3 alb = rt_hair_albedo(&hp);
        mc->hair_albedo = alb;
        mc->mesh_albedo = mesh_alb;
    }
    return s->nmats++;
}

/* ---- scene ---- */

static enum RTCBuildQuality geom_quality(const rt_scene *s)
{
    return s->opts.build == RT_BUILD_FAST ? RTC_BUILD_QUALITY_LOW
           : s->opts.build == RT_BUILD_HIGH ? RTC_BUILD_QUALITY_HIGH
                                            : RTC_BUILD_QUALITY_MEDIUM;
}

static void scene_make_embree(rt_scene *s)
{
    s->es = rtcNewScene(s->dev->edev);
    int flags = RTC_SCENE_FLAG_NONE;
    if (s->opts.compact) flags |= RTC_SCENE_FLAG_COMPACT;
    if (s->opts.dynamic) flags |= RTC_SCENE_FLAG_DYNAMIC;
    rtcSetSceneFlags(s->es, (enum RTCSceneFlags)flags);
    /* Embree honours per-geometry qualities (REFIT among them) only in its two-level mode,
     * which a LOW scene quality selects: so a dynamic scene is LOW at the top, with meshes
     * that refit and other geometry built at the requested quality. */
    rtcSetSceneBuildQuality(s->es, s->opts.dynamic ? RTC_BUILD_QUALITY_LOW : geom_quality(s));
}

rt_scene *rt_scene_new(rt_device *dev, const rt_scene_opts *opts, sp_err *err)
{
    rt_scene *s = calloc(1, sizeof *s);
    if (!s) { sp_err_set(err, "rt_scene_new: out of memory"); return NULL; }
    s->dev = dev;
    if (opts) s->opts = *opts;
    else s->opts.build = RT_BUILD_MEDIUM;
    scene_make_embree(s);
    int bad = rt_device_error(dev, err, "rt_scene_new");
    if (!bad && !s->es) bad = sp_err_set(err, "rt_scene_new: rtcNewScene failed");
    if (bad) {
        if (s->es) rtcReleaseScene(s->es);
        free(s);
        return NULL;
    }
    return s;
}

static void geom_free(rt_geom *g)
{
    if (g->g) rtcReleaseGeometry(g->g);
    free(g->normals);
    free(g->uvs);
    free(g->attrib);
    free(g->tris);
    free(g->prim_material);
    free(g->prim_label);
    free(g->seg_attrib);
    memset(g, 0, sizeof *g);
}

void rt_scene_clear(rt_scene *s)
{
    for (int i = 0; i < s->ngeoms; i++) geom_free(&s->geoms[i]);
    s->ngeoms = 0;
    for (int i = 0; i < s->nmats; i++) mat_release(&s->mats[i]);
    s->nmats = 0;
    s->nlights = 0;
    rtcReleaseScene(s->es);
    scene_make_embree(s);
    s->committed = 0;
}

void rt_scene_free(rt_scene *s)
{
    if (!s) return;
    for (int i = 0; i < s->ngeoms; i++) geom_free(&s->geoms[i]);
    for (int i = 0; i < s->nmats; i++) mat_release(&s->mats[i]);
    free(s->geoms);
    free(s->mats);
    free(s->mcache);
    free(s->lights);
    if (s->es) rtcReleaseScene(s->es);
    free(s);
}

static rt_geom *geom_push(rt_scene *s, sp_err *err)
{
    if (s->ngeoms == s->capgeoms) {
        int cap = s->capgeoms ? 2 * s->capgeoms : 16;
        rt_geom *n = realloc(s->geoms, (size_t)cap * sizeof *n);
        if (!n) { sp_err_set(err, "rt_scene: out of memory"); return NULL; }
        s->geoms = n;
        s->capgeoms = cap;
    }
    rt_geom *g = &s->geoms[s->ngeoms];
    memset(g, 0, sizeof *g);
    return g;
}

static void *dup_array(const void *src, size_t bytes, int *oom)
{
    if (!src) return NULL;
    void *d = malloc(bytes ? bytes : 1);
    if (!d) { *oom = 1; return NULL; }
    memcpy(d, src, bytes);
    return d;
}

static void geom_flag_materials(rt_scene *s, rt_geom *g)
{
    for (int i = 0; i < g->nprim; i++) {
        const rt_material *m = &s->mats[g->prim_material[i]];
        if (m->type == RT_MAT_DIELECTRIC) g->has_dielectric = 1;
        if (m->flags & RT_MATF_AOV_TRANSPARENT) g->has_aov_transparent = 1;
    }
}

/* Shadow rays pass through dielectrics ("caustics off", see rt_render.c). */
static void occlusion_filter(const struct RTCFilterFunctionNArguments *args);

int rt_scene_add_mesh(rt_scene *s, const rt_mesh_desc *d, sp_err *err)
{
    if (!d || d->num_vertices <= 0 || d->num_triangles <= 0 || !d->positions || !d->triangles)
        return sp_err_set(err, "rt_scene_add_mesh: need vertices, positions and triangles");
    for (int i = 0; i < 3 * d->num_triangles; i++)
        if (d->triangles[i] >= (uint32_t)d->num_vertices)
            return sp_err_set(err, "rt_scene_add_mesh: triangle %d refers to vertex %u of %d",
                              i / 3, d->triangles[i], d->num_vertices);
    for (int i = 0; i < d->num_triangles; i++) {
        int m = d->tri_material ? d->tri_material[i] : d->material;
        if (m < 0 || m >= s->nmats)
            return sp_err_set(err, "rt_scene_add_mesh: triangle %d has material %d of %d", i, m,
                              s->nmats);
    }
    rt_geom *g = geom_push(s, err);
    if (!g) return -1;
    g->kind = RT_GEOM_MESH;
    g->nv = d->num_vertices;
    g->nprim = d->num_triangles;
    size_t nv = (size_t)d->num_vertices, nt = (size_t)d->num_triangles;
    int oom = 0;
    g->normals = dup_array(d->normals, nv * 3 * sizeof(float), &oom);
    g->uvs = dup_array(d->uvs, nv * 2 * sizeof(float), &oom);
    g->attrib = dup_array(d->attrib, nv * 3 * sizeof(float), &oom);
    g->tris = dup_array(d->triangles, nt * 3 * sizeof(uint32_t), &oom);
    g->prim_material = malloc(nt * sizeof(int32_t));
    g->prim_label = malloc(nt * sizeof(uint16_t));
    if (oom || !g->prim_material || !g->prim_label) {
        geom_free(g);
        return sp_err_set(err, "rt_scene_add_mesh: out of memory (%d triangles)", d->num_triangles);
    }
    for (size_t i = 0; i < nt; i++) {
        g->prim_material[i] = d->tri_material ? d->tri_material[i] : d->material;
        g->prim_label[i] = d->tri_label ? d->tri_label[i] : d->label;
    }
    g->g = rtcNewGeometry(s->dev->edev, RTC_GEOMETRY_TYPE_TRIANGLE);
    float *vb = g->g ? rtcSetNewGeometryBuffer(g->g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                               3 * sizeof(float), nv) : NULL;
    uint32_t *ib = g->g ? rtcSetNewGeometryBuffer(g->g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                  3 * sizeof(uint32_t), nt) : NULL;
    if (!vb || !ib) {
        geom_free(g);
        if (rt_device_error(s->dev, err, "rt_scene_add_mesh")) return -1;
        return sp_err_set(err, "rt_scene_add_mesh: Embree buffer allocation failed");
    }
    memcpy(vb, d->positions, nv * 3 * sizeof(float));
    memcpy(ib, d->triangles, nt * 3 * sizeof(uint32_t));
    g->pos = vb;
    /* Meshes of a DYNAMIC scene are refit (not rebuilt) when only their positions change. */
    rtcSetGeometryBuildQuality(g->g, s->opts.dynamic ? RTC_BUILD_QUALITY_REFIT : geom_quality(s));
    geom_flag_materials(s, g);
    if (g->has_dielectric) {
        rtcSetGeometryOccludedFilterFunction(g->g, occlusion_filter);
        rtcSetGeometryUserData(g->g, s);
    }
    rtcCommitGeometry(g->g);
    unsigned id = rtcAttachGeometry(s->es, g->g);
    if (rt_device_error(s->dev, err, "rt_scene_add_mesh")) {
        if (id != RTC_INVALID_GEOMETRY_ID) rtcDetachGeometry(s->es, id);
        geom_free(g);
        return -1;
    }
    if ((int)id != s->ngeoms) {
        geom_free(g);
        return sp_err_set(err, "rt_scene_add_mesh: unexpected Embree geometry id %u", id);
    }
    s->committed = 0;
    return s->ngeoms++;
}

int rt_scene_update_mesh(rt_scene *s, int id, const float *positions, const float *normals,
                         sp_err *err)
{
    if (id < 0 || id >= s->ngeoms || s->geoms[id].kind != RT_GEOM_MESH || !positions)
        return sp_err_set(err, "rt_scene_update_mesh: %d is not a mesh id", id);
    rt_geom *g = &s->geoms[id];
    memcpy(g->pos, positions, (size_t)g->nv * 3 * sizeof(float));
    if (normals && g->normals) memcpy(g->normals, normals, (size_t)g->nv * 3 * sizeof(float));
    rtcUpdateGeometryBuffer(g->g, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(g->g);
    s->committed = 0;
    return rt_device_error(s->dev, err, "rt_scene_update_mesh");
}

int rt_scene_add_curves(rt_scene *s, const rt_curves_desc *d, sp_err *err)
{
    if (!d || d->num_strands <= 0 || !d->strand_points || !d->points)
        return sp_err_set(err, "rt_scene_add_curves: need strands and points");
    size_t npts = 0, nseg = 0;
    for (int i = 0; i < d->num_strands; i++) {
        int n = d->strand_points[i];
        if (n < 2) return sp_err_set(err, "rt_scene_add_curves: strand %d has %d points (need >= 2)", i, n);
        int m = d->strand_material ? d->strand_material[i] : d->material;
        if (m < 0 || m >= s->nmats)
            return sp_err_set(err, "rt_scene_add_curves: strand %d has material %d of %d", i, m, s->nmats);
        npts += (size_t)n + 2;
        nseg += (size_t)n - 1;
    }
    rt_geom *g = geom_push(s, err);
    if (!g) return -1;
    g->kind = RT_GEOM_CURVES;
    g->flat = d->shape == RT_CURVE_FLAT;
    g->nprim = (int)nseg;
    g->prim_material = malloc(nseg * sizeof(int32_t));
    g->prim_label = malloc(nseg * sizeof(uint16_t));
    g->seg_attrib = d->strand_attrib ? malloc(nseg * 3 * sizeof(float)) : NULL;
    if (!g->prim_material || !g->prim_label || (d->strand_attrib && !g->seg_attrib)) {
        geom_free(g);
        return sp_err_set(err, "rt_scene_add_curves: out of memory (%zu segments)", nseg);
    }
    enum RTCGeometryType type;
    if (d->basis == RT_CURVE_LINEAR)
        type = d->shape == RT_CURVE_FLAT ? RTC_GEOMETRY_TYPE_FLAT_LINEAR_CURVE
                                         : RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE;
    else if (d->basis == RT_CURVE_CATMULL_ROM)
        type = d->shape == RT_CURVE_FLAT ? RTC_GEOMETRY_TYPE_FLAT_CATMULL_ROM_CURVE
                                         : RTC_GEOMETRY_TYPE_ROUND_CATMULL_ROM_CURVE;
    else
        type = d->shape == RT_CURVE_FLAT ? RTC_GEOMETRY_TYPE_FLAT_BSPLINE_CURVE
                                         : RTC_GEOMETRY_TYPE_ROUND_BSPLINE_CURVE;
    g->g = rtcNewGeometry(s->dev->edev, type);
    if (g->g) rtcSetGeometryBuildQuality(g->g, geom_quality(s));
    float *vb = g->g ? rtcSetNewGeometryBuffer(g->g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                               4 * sizeof(float), npts) : NULL;
    uint32_t *ib = g->g ? rtcSetNewGeometryBuffer(g->g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT,
                                                  sizeof(uint32_t), nseg) : NULL;
    if (!vb || !ib) {
        geom_free(g);
        if (rt_device_error(s->dev, err, "rt_scene_add_curves")) return -1;
        return sp_err_set(err, "rt_scene_add_curves: Embree buffer allocation failed");
    }
    size_t src = 0, dst = 0, seg = 0;
    for (int i = 0; i < d->num_strands; i++) {
        int n = d->strand_points[i];
        const float *p = d->points + 4 * src;
        size_t first = dst;
        memcpy(vb + 4 * dst++, p, 4 * sizeof(float));
        memcpy(vb + 4 * dst, p, (size_t)n * 4 * sizeof(float));
        dst += (size_t)n;
        memcpy(vb + 4 * dst++, p + 4 * (n - 1), 4 * sizeof(float));
        for (int k = 0; k < n - 1; k++, seg++) {
            /* cubic segments start at the replicated point; linear ones at the point itself */
            ib[seg] = (uint32_t)(first + (size_t)k + (d->basis == RT_CURVE_LINEAR ? 1 : 0));
            g->prim_material[seg] = d->strand_material ? d->strand_material[i] : d->material;
            g->prim_label[seg] = d->strand_label ? d->strand_label[i] : d->label;
            if (g->seg_attrib) memcpy(g->seg_attrib + 3 * seg, d->strand_attrib + 3 * i, 3 * sizeof(float));
        }
        src += (size_t)n;
    }
    g->nv = (int)npts;
    geom_flag_materials(s, g);
    if (g->has_dielectric) {
        rtcSetGeometryOccludedFilterFunction(g->g, occlusion_filter);
        rtcSetGeometryUserData(g->g, s);
    }
    rtcCommitGeometry(g->g);
    unsigned id = rtcAttachGeometry(s->es, g->g);
    if (rt_device_error(s->dev, err, "rt_scene_add_curves")) {
        if (id != RTC_INVALID_GEOMETRY_ID) rtcDetachGeometry(s->es, id);
        geom_free(g);
        return -1;
    }
    if ((int)id != s->ngeoms) {
        geom_free(g);
        return sp_err_set(err, "rt_scene_add_curves: unexpected Embree geometry id %u", id);
    }
    s->committed = 0;
    return s->ngeoms++;
}

int rt_scene_commit(rt_scene *s, sp_err *err)
{
    rtcCommitScene(s->es);
    if (rt_device_error(s->dev, err, "rt_scene_commit")) return -1;
    s->committed = 1;
    return 0;
}

static void occlusion_filter(const struct RTCFilterFunctionNArguments *args)
{
    const rt_scene *s = args->geometryUserPtr;
    for (unsigned i = 0; i < args->N; i++) {
        if (args->valid[i] != -1) continue;
        /* RTCHitN layout (rtcore_ray.h): Ng xyz, u, v, primID, geomID, each N wide. */
        unsigned prim = ((const unsigned *)args->hit)[5 * args->N + i];
        unsigned geom = ((const unsigned *)args->hit)[6 * args->N + i];
        if (s->mats[s->geoms[geom].prim_material[prim]].type == RT_MAT_DIELECTRIC)
            args->valid[i] = 0;
    }
}

int rt_scene_material_count(const rt_scene *s) { return s->nmats; }

const rt_material *rt_scene_material(const rt_scene *s, int i)
{
    return i >= 0 && i < s->nmats ? &s->mats[i] : NULL;
}

int rt_scene_geometry_count(const rt_scene *s) { return s->ngeoms; }

int rt_scene_is_curves(const rt_scene *s, int id)
{
    return id >= 0 && id < s->ngeoms && s->geoms[id].kind == RT_GEOM_CURVES;
}

int rt_scene_mesh_triangles(const rt_scene *s, int id, int *num_triangles, const uint32_t **triangles,
                            const int32_t **tri_material)
{
    if (id < 0 || id >= s->ngeoms || s->geoms[id].kind != RT_GEOM_MESH) return -1;
    const rt_geom *g = &s->geoms[id];
    *num_triangles = g->nprim;
    *triangles = g->tris;
    *tri_material = g->prim_material;
    return 0;
}

const float *rt_texture_data(const rt_texture *t, int *w, int *h, int *channels)
{
    *w = t->w;
    *h = t->h;
    *channels = t->c;
    return t->data;
}
