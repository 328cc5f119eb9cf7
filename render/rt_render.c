/* rt_render: the integrator, the AOVs and the visibility query.
 *
 * Unidirectional path tracing with next-event estimation: at every non-delta vertex one
 * environment sample (importance-sampled from the map) and the optional distant key light are
 * connected by shadow rays, and the BSDF-sampled continuation that escapes to the environment
 * is weighted against the environment sample by the power heuristic (Veach 1995), each
 * strategy using the other's pdf for the same direction. Russian roulette after rr_depth.
 *
 * Dielectrics follow a "caustics off" rule, as production renderers offer it: camera rays and
 * their purely specular continuations refract and reflect at dielectrics exactly (what lies
 * under a refracting shell is seen through it, the shell mirrors the environment), but once a
 * path has scattered off a non-delta surface, dielectrics are crossed in a straight line with
 * weight 1, and shadow rays pass through them too (an occlusion filter in rt_scene.c). Light
 * sampling and BSDF sampling then see the same world, so MIS stays consistent, and surfaces
 * under a shell are lit by NEE instead of by chance refracted paths (no noise from the shell).
 *
 * Determinism: sample k of pixel (i, j) draws its numbers from rt_sampler (scrambled Sobol pairs,
 * hashed PCG past them), a function of (seed, pixel index, k, dimension) only; the pixel's
 * samples are summed in order by one thread. So the bytes do not depend on the number of
 * threads or on which thread ran which tile.
 *
 * AOVs: alpha, albedo and normal from the path samples (coverage-weighted); depth, template
 * coordinates and label from one extra ray through the pixel centre (exact ids, no blending of
 * template coordinates across silhouettes). Both skip AOV_TRANSPARENT surfaces. */
#include <math.h>
#include <stdlib.h>
#include <stdatomic.h>
#include <string.h>

#include "rt_bsdf.h"
#include "rt_internal.h"
#include "rt_light.h"
#include "rt_sampler.h"
#include "sp_rng.h"

#define TILE 16
#define MAX_PASS 16 /* straight crossings of dielectric / transparent surfaces per segment */

static inline float maxf(float a, float b) { return a > b ? a : b; }
static inline float max3(sp_v3 v) { return maxf(v.x, maxf(v.y, v.z)); }
static inline sp_v3 v3(float x, float y, float z) { return sp_v3_make(x, y, z); }
static inline int finite3(sp_v3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

rt_settings rt_settings_default(void)
{
    rt_settings s;
    memset(&s, 0, sizeof s);
    s.spp = 16;
    s.max_depth = 6;
    s.rr_depth = 3;
    return s;
}

rt_frame *rt_frame_new(int w, int h, sp_err *err)
{
    if (w <= 0 || h <= 0) {
        sp_err_set(err, "rt_frame_new: size must be >= 1x1 (got %dx%d)", w, h);
        return NULL;
    }
    rt_frame *f = calloc(1, sizeof *f);
    if (!f) {
        sp_err_set(err, "rt_frame_new: out of memory");
        return NULL;
    }
    size_t n = (size_t)w * (size_t)h;
    f->width = w;
    f->height = h;
    f->rgb = calloc(3 * n, sizeof(float));
    f->alpha = calloc(n, sizeof(float));
    f->depth = calloc(n, sizeof(float));
    f->normal = calloc(3 * n, sizeof(float));
    f->tmpl = calloc(3 * n, sizeof(float));
    f->albedo = calloc(3 * n, sizeof(float));
    f->label = calloc(n, sizeof(uint16_t));
    f->variance = calloc(n, sizeof(float));
    f->samples = calloc(n, sizeof(uint32_t));
    if (!f->rgb || !f->alpha || !f->depth || !f->normal || !f->tmpl || !f->albedo || !f->label ||
        !f->variance || !f->samples) {
        rt_frame_free(f);
        sp_err_set(err, "rt_frame_new: out of memory (%dx%d)", w, h);
        return NULL;
    }
    return f;
}

void rt_frame_free(rt_frame *f)
{
    if (!f) return;
    free(f->rgb);
    free(f->alpha);
    free(f->depth);
    free(f->normal);
    free(f->tmpl);
    free(f->albedo);
    free(f->label);
    free(f->variance);
    free(f->samples);
    free(f);
}

/* ---- camera ---- */

int rt_camera_project(const rt_camera *cam, const float p[3], float *u, float *v, float *z)
{
    float xc[3];
    for (int r = 0; r < 3; r++)
        xc[r] = cam->R[r][0] * p[0] + cam->R[r][1] * p[1] + cam->R[r][2] * p[2] + cam->t[r];
    *z = xc[2];
    if (!(xc[2] > 0.0f)) return 0;
    *u = cam->fx * xc[0] / xc[2] + cam->cx;
    *v = cam->fy * xc[1] / xc[2] + cam->cy;
    return 1;
}

static sp_v3 cam_center(const rt_camera *c)
{
    /* C = -R^T t */
    return v3(-(c->R[0][0] * c->t[0] + c->R[1][0] * c->t[1] + c->R[2][0] * c->t[2]),
              -(c->R[0][1] * c->t[0] + c->R[1][1] * c->t[1] + c->R[2][1] * c->t[2]),
              -(c->R[0][2] * c->t[0] + c->R[1][2] * c->t[1] + c->R[2][2] * c->t[2]));
}

/* World direction through continuous pixel (u, v), scaled so that its camera z is 1. */
static sp_v3 cam_dir(const rt_camera *c, float u, float v)
{
    float x = (u - c->cx) / c->fx, y = (v - c->cy) / c->fy;
    return v3(c->R[0][0] * x + c->R[1][0] * y + c->R[2][0], c->R[0][1] * x + c->R[1][1] * y + c->R[2][1],
              c->R[0][2] * x + c->R[1][2] * y + c->R[2][2]);
}

/* Does the camera have a thin lens or motion (rt.h)? Zero: the pinhole, today's rays. */
static int cam_lens_on(const rt_camera *c) { return c->aperture_radius > 0 && c->focus_distance > 0; }
static int cam_motion_on(const rt_camera *c)
{
    return c->motion_rot[0] != 0 || c->motion_rot[1] != 0 || c->motion_rot[2] != 0;
}

/* v rotated about axis w by |w| radians (Rodrigues). */
static sp_v3 rot_vec(sp_v3 w, sp_v3 v)
{
    float th = sp_v3_len(w);
    if (!(th > 0)) return v;
    sp_v3 k = sp_v3_scale(w, 1.0f / th);
    float cs = cosf(th), sn = sinf(th);
    return sp_v3_add(sp_v3_add(sp_v3_scale(v, cs), sp_v3_scale(sp_v3_cross(k, v), sn)),
                     sp_v3_scale(k, sp_v3_dot(k, v) * (1.0f - cs)));
}

/* Primary ray through continuous pixel (u, v) of a camera with a thin lens and/or motion
 * (rt.h): the lens point from one sampler pair (concentric disc mapping, Shirley-Chiu), the
 * shutter time from the next (first value); both are drawn only when the effect is on. In
 * camera space the ray leaves lens point L = (a dx, a dy, 0) towards the point of the pinhole
 * ray at z = focus_distance, then the shutter's rotation exp(tau w), tau in [-1/2, 1/2),
 * turns both about the camera centre. d is normalised. */
static void cam_ray(const rt_camera *c, sp_v3 center, float u, float v, rt_sampler *smp, sp_v3 *o, sp_v3 *d)
{
    sp_v3 p = v3((u - c->cx) / c->fx, (v - c->cy) / c->fy, 1.0f), l = v3(0, 0, 0);
    if (cam_lens_on(c)) {
        float a, b;
        rt_sampler_2d(smp, &a, &b);
        a = 2.0f * a - 1.0f;
        b = 2.0f * b - 1.0f;
        float r = 0, phi = 0;
        if (a != 0 || b != 0) {
            if (fabsf(a) > fabsf(b)) { r = a; phi = (float)SP_PI * 0.25f * (b / a); }
            else { r = b; phi = (float)SP_PI * 0.5f - (float)SP_PI * 0.25f * (a / b); }
        }
        l = v3(c->aperture_radius * r * cosf(phi), c->aperture_radius * r * sinf(phi), 0);
        p = sp_v3_sub(sp_v3_scale(p, c->focus_distance), l);
    }
    if (cam_motion_on(c)) {
        float t, unused;
        rt_sampler_2d(smp, &t, &unused);
        sp_v3 w = sp_v3_scale(v3(c->motion_rot[0], c->motion_rot[1], c->motion_rot[2]), t - 0.5f);
        p = rot_vec(w, p);
        l = rot_vec(w, l);
    }
    /* camera -> world: R^T */
    sp_v3 lw = v3(c->R[0][0] * l.x + c->R[1][0] * l.y + c->R[2][0] * l.z,
                  c->R[0][1] * l.x + c->R[1][1] * l.y + c->R[2][1] * l.z,
                  c->R[0][2] * l.x + c->R[1][2] * l.y + c->R[2][2] * l.z);
    *o = sp_v3_add(center, lw);
    *d = sp_v3_norm(v3(c->R[0][0] * p.x + c->R[1][0] * p.y + c->R[2][0] * p.z,
                       c->R[0][1] * p.x + c->R[1][1] * p.y + c->R[2][1] * p.z,
                       c->R[0][2] * p.x + c->R[1][2] * p.y + c->R[2][2] * p.z));
}

/* ---- rays ---- */

static inline float int_as_float(int32_t i) { float f; memcpy(&f, &i, 4); return f; }
static inline int32_t float_as_int(float f) { int32_t i; memcpy(&i, &f, 4); return i; }

/* Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection" (RT Gems 6):
 * moves p off the surface along n by a few ulps, independent of the scene's scale. */
static sp_v3 offset_origin(sp_v3 p, sp_v3 n)
{
    const float origin = 1.0f / 32.0f, fscale = 1.0f / 65536.0f, iscale = 256.0f;
    int32_t ox = (int32_t)(iscale * n.x), oy = (int32_t)(iscale * n.y), oz = (int32_t)(iscale * n.z);
    sp_v3 pi = v3(int_as_float(float_as_int(p.x) + (p.x < 0 ? -ox : ox)),
                  int_as_float(float_as_int(p.y) + (p.y < 0 ? -oy : oy)),
                  int_as_float(float_as_int(p.z) + (p.z < 0 ? -oz : oz)));
    return v3(fabsf(p.x) < origin ? p.x + fscale * n.x : pi.x, fabsf(p.y) < origin ? p.y + fscale * n.y : pi.y,
              fabsf(p.z) < origin ? p.z + fscale * n.z : pi.z);
}

typedef struct hit {
    int valid;
    float t;
    unsigned geom, prim;
    float u, v;
    sp_v3 ng_embree;
} hit;

static hit trace(const rt_scene *s, sp_v3 o, sp_v3 d, float tnear, float tfar)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRayHit rh;
    rh.ray.org_x = o.x; rh.ray.org_y = o.y; rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
    rh.ray.tnear = tnear;
    rh.ray.tfar = tfar;
    rh.ray.time = 0;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s->es, &ctx, &rh);
    hit h;
    h.valid = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    h.t = rh.ray.tfar;
    h.geom = rh.hit.geomID;
    h.prim = rh.hit.primID;
    h.u = rh.hit.u;
    h.v = rh.hit.v;
    h.ng_embree = v3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    return h;
}

static int occluded(const rt_scene *s, sp_v3 o, sp_v3 d, float tnear, float tfar)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    struct RTCRay r;
    r.org_x = o.x; r.org_y = o.y; r.org_z = o.z;
    r.dir_x = d.x; r.dir_y = d.y; r.dir_z = d.z;
    r.tnear = tnear;
    r.tfar = tfar;
    r.time = 0;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(s->es, &ctx, &r);
    return r.tfar < 0.0f;
}

/* ---- surface interaction ---- */

typedef struct surf {
    sp_v3 p, ng, ns;   /* ng: outward/front geometric normal (unit); ns: shading normal */
    sp_v3 tangent;     /* curves: along the fibre */
    sp_v3 axis;        /* curves: the point on the axis at the hit's curve parameter */
    float radius;      /* curves */
    float uv[2];
    int has_uv, curve, flat;
    const rt_material *m;
    const rt_geom *g;
    uint16_t label;
    const rt_mat_cache *mc; /* the material's precomputed shading constants */
} surf;

static void surf_from_hit(const rt_scene *s, const hit *h, sp_v3 o, sp_v3 d, surf *sf)
{
    const rt_geom *g = &s->geoms[h->geom];
    sf->g = g;
    sf->m = &s->mats[g->prim_material[h->prim]];
    sf->mc = &s->mcache[g->prim_material[h->prim]];
    sf->label = g->prim_label[h->prim];
    sf->p = sp_v3_add(o, sp_v3_scale(d, h->t));
    sf->has_uv = 0;
    sf->curve = g->kind == RT_GEOM_CURVES;
    if (!sf->curve) {
        const uint32_t *tri = g->tris + 3 * h->prim;
        const float *p0 = g->pos + 3 * tri[0], *p1 = g->pos + 3 * tri[1], *p2 = g->pos + 3 * tri[2];
        sp_v3 e1 = v3(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]);
        sp_v3 e2 = v3(p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]);
        sp_v3 ng = sp_v3_norm(sp_v3_cross(e1, e2));
        float b0 = 1.0f - h->u - h->v, b1 = h->u, b2 = h->v;
        /* Position from barycentrics (more precise than o + t d far from the origin). */
        sf->p = v3(b0 * p0[0] + b1 * p1[0] + b2 * p2[0], b0 * p0[1] + b1 * p1[1] + b2 * p2[1],
                   b0 * p0[2] + b1 * p1[2] + b2 * p2[2]);
        sf->ng = ng;
        sf->ns = ng;
        if (g->normals) {
            const float *n0 = g->normals + 3 * tri[0], *n1 = g->normals + 3 * tri[1], *n2 = g->normals + 3 * tri[2];
            sp_v3 n = v3(b0 * n0[0] + b1 * n1[0] + b2 * n2[0], b0 * n0[1] + b1 * n1[1] + b2 * n2[1],
                         b0 * n0[2] + b1 * n1[2] + b2 * n2[2]);
            float l = sp_v3_len(n);
            if (l > 1e-12f) {
                n = sp_v3_scale(n, 1.0f / l);
                /* Vertex normals are trusted for orientation only if they agree with the face. */
                sf->ns = sp_v3_dot(n, ng) >= 0 ? n : sp_v3_scale(n, -1.0f);
            }
        }
        sf->tangent = sp_v3_norm(e1);
        if (g->uvs) {
            const float *t0 = g->uvs + 2 * tri[0], *t1 = g->uvs + 2 * tri[1], *t2 = g->uvs + 2 * tri[2];
            sf->uv[0] = b0 * t0[0] + b1 * t1[0] + b2 * t2[0];
            sf->uv[1] = b0 * t0[1] + b1 * t1[1] + b2 * t2[1];
            sf->has_uv = 1;
            /* dp/du from the triangle's uv parametrisation, for normal maps. */
            float du1 = t1[0] - t0[0], dv1 = t1[1] - t0[1], du2 = t2[0] - t0[0], dv2 = t2[1] - t0[1];
            float det = du1 * dv2 - du2 * dv1;
            if (fabsf(det) > 1e-20f) {
                float r = 1.0f / det;
                sp_v3 dpdu = sp_v3_scale(sp_v3_sub(sp_v3_scale(e1, dv2), sp_v3_scale(e2, dv1)), r);
                if (sp_v3_len(dpdu) > 0) sf->tangent = sp_v3_norm(dpdu);
            }
        }
    } else {
        float P[4], dP[4];
        rtcInterpolate1(g->g, h->prim, h->u, h->v, RTC_BUFFER_TYPE_VERTEX, 0, P, dP, NULL, 4);
        sf->tangent = sp_v3_norm(v3(dP[0], dP[1], dP[2]));
        sf->axis = v3(P[0], P[1], P[2]);
        sf->radius = P[3] > 0 ? P[3] : 1e-6f;
        sf->flat = g->flat;
        sp_v3 n = sp_v3_norm(h->ng_embree);
        if (!(sp_v3_len(n) > 0.5f)) n = sp_v3_scale(d, -1.0f);
        sf->ng = n;
        sf->ns = n;
    }
}

/* Shading albedo and roughness of a surface point (textures applied). */
static sp_v3 surf_albedo(const surf *sf, float *rough)
{
    const rt_material *m = sf->m;
    sp_v3 a = v3(m->albedo[0], m->albedo[1], m->albedo[2]);
    *rough = m->roughness;
    if (sf->has_uv && m->albedo_tex) {
        float c[4] = {1, 1, 1, 1};
        rt_texture_sample(m->albedo_tex, sf->uv[0], sf->uv[1], c);
        if (m->albedo_tex->c >= 3) a = sp_v3_mul(a, v3(c[0], c[1], c[2]));
        else a = sp_v3_scale(a, c[0]);
    }
    if (sf->has_uv && m->roughness_tex) {
        float c[4] = {1, 1, 1, 1};
        rt_texture_sample(m->roughness_tex, sf->uv[0], sf->uv[1], c);
        *rough *= c[0];
    }
    return a;
}

/* Builds the BSDF at a surface point seen from direction wo. Returns the albedo for the AOV. */
static sp_v3 setup_bsdf(const surf *sf, sp_v3 wo, rt_bsdf *b, sp_v3 *aov_normal)
{
    const rt_material *m = sf->m;
    memset(b, 0, sizeof *b);
    if (m->type == RT_MAT_DIELECTRIC) {
        b->kind = RT_BSDF_DIELECTRIC;
        b->n = sf->ns;
        b->ng = sf->ng;
        b->eta = m->ior;
        b->thin = (m->flags & RT_MATF_THIN) != 0;
        *aov_normal = sf->ns;
        return v3(1, 1, 1);
    }
    if (sf->curve) {
        sp_v3 x = sf->tangent;
        sp_v3 z = sp_v3_sub(wo, sp_v3_scale(x, sp_v3_dot(wo, x)));
        if (sp_v3_len(z) < 1e-6f) {
            sp_v3 t, bb;
            sp_basis(x, &t, &bb);
            z = t;
        }
        z = sp_v3_norm(z);
        sp_v3 y = sp_v3_cross(z, x);
        if (m->type == RT_MAT_HAIR) {
            b->kind = RT_BSDF_HAIR;
            b->t = x; b->b = y; b->n = z;
            b->ng = sf->ng;
            b->hp = sf->mc->hair_params;
            b->hprep = &sf->mc->hair;
            /* h from the hit's surface normal in the local frame (round curves), or across
             * the ribbon (flat: Embree's normal faces the ray, so h is 0 there: use v). */
            sp_v3 nl = v3(sp_v3_dot(sf->ng, x), sp_v3_dot(sf->ng, y), sp_v3_dot(sf->ng, z));
            float wol[3] = {sp_v3_dot(wo, x), sp_v3_dot(wo, y), sp_v3_dot(wo, z)};
            float nla[3] = {nl.x, nl.y, nl.z};
            if (sf->flat) {
                float hh = sp_v3_dot(sp_v3_sub(sf->p, sf->axis), y) / sf->radius;
                b->h = hh < -1 ? -1 : (hh > 1 ? 1 : hh);
            } else {
                b->h = rt_hair_h_from_normal(wol, nla);
            }
            rt_hair_point_setup(b->hprep, b->h, wol, &b->hpt);
            *aov_normal = sf->ng;
            return sf->mc->hair_albedo;
        }
        /* other materials on curves: a diffuse tube */
    }
    float rough;
    sp_v3 alb = surf_albedo(sf, &rough);
    if (m->type == RT_MAT_HAIR) alb = sf->mc->mesh_albedo;
    rt_bsdf_layered_from_material(b, m, alb, rough);
    /* two-sided: put both normals on wo's side */
    sp_v3 ng = sf->ng, ns = sf->ns;
    if (sp_v3_dot(wo, ng) < 0) { ng = sp_v3_scale(ng, -1.0f); ns = sp_v3_scale(ns, -1.0f); }
    if (m->normal_tex && sf->has_uv && !sf->curve) {
        float c[4] = {0.5f, 0.5f, 1, 1};
        rt_texture_sample(m->normal_tex, sf->uv[0], sf->uv[1], c);
        sp_v3 t = sp_v3_norm(sp_v3_sub(sf->tangent, sp_v3_scale(ns, sp_v3_dot(sf->tangent, ns))));
        sp_v3 bt = sp_v3_cross(ns, t);
        float k = m->normal_strength;
        sp_v3 nt = v3((2 * c[0] - 1) * k, (2 * c[1] - 1) * k, 2 * c[2] - 1);
        sp_v3 n = sp_v3_norm(sp_v3_add(sp_v3_add(sp_v3_scale(t, nt.x), sp_v3_scale(bt, nt.y)), sp_v3_scale(ns, nt.z)));
        if (sp_v3_len(n) > 0.5f) ns = n;
    }
    /* A shading normal facing away from wo would make the BSDF black: fall back to ng. */
    if (sp_v3_dot(wo, ns) <= 1e-4f) ns = ng;
    b->n = ns;
    b->ng = ng;
    sp_basis(ns, &b->t, &b->b);
    *aov_normal = ns;
    return alb;
}

/* ---- render ---- */

typedef struct render_ctx {
    const rt_scene *s;
    const rt_camera *cam;
    const rt_env *env;
    const rt_settings *st;
    rt_frame *out;
    sp_v3 cam_o;
    float env_scale;
    sp_m3 env_rot, env_rot_inv; /* world <- map, map <- world */
    int key_on;
    sp_v3 key_dir, key_E;
    int tiles_x, ntiles;
    _Atomic int *tiles_done; /* for the progress callback */
    struct { uint64_t rays, shadow; char pad[48]; } *count; /* per thread, padded */
} render_ctx;

static sp_v3 env_radiance_pdf(const render_ctx *c, sp_v3 d, float *pdf)
{
    return sp_v3_scale(rt_env_lookup_pdf(c->env, sp_m3_apply(c->env_rot_inv, d), pdf), c->env_scale);
}

static inline float power_heuristic(float a, float b)
{
    float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0.0f;
}

/* Ray start for a new segment leaving a surface point in direction d. */
static void spawn(const surf *sf, sp_v3 d, sp_v3 *o, float *tnear)
{
    if (sf->curve) {
        /* Curves: start at the hit and skip the fibre's own thickness (a chord of the tube is
         * at most 2r / sin(angle to the axis)). */
        float sa = sqrtf(maxf(0.0f, 1.0f - sp_v3_dot(d, sf->tangent) * sp_v3_dot(d, sf->tangent)));
        *o = sf->p;
        *tnear = 2.05f * sf->radius / maxf(sa, 0.25f);
        return;
    }
    *o = offset_origin(sf->p, sp_v3_dot(d, sf->ng) >= 0 ? sf->ng : sp_v3_scale(sf->ng, -1.0f));
    *tnear = 0.0f;
}

/* The state of one camera path. */
typedef struct path {
    sp_v3 o, d;         /* the next segment's origin and direction */
    float tnear;
    sp_v3 L, beta;      /* radiance so far, throughput */
    int depth;          /* scattering events so far */
    int nonspec;        /* some vertex was not a delta: dielectrics are now crossed straight */
    int prev_delta;     /* the last vertex was a delta (no MIS for what the segment finds) */
    float prev_pdf;     /* the BSDF pdf of the last sampled direction */
    int passes;         /* straight crossings on this segment */
    uint64_t rays, shadow;
    int hair;           /* hair scattering events so far (rt_settings.hair_bounces) */
} path;

/* Adds beta x to the path's radiance; after the first vertex clamped to clamp_indirect. */
static void path_add(const render_ctx *c, path *pt, sp_v3 x)
{
    sp_v3 contrib = sp_v3_mul(pt->beta, x);
    if (pt->depth > 0 && c->st->clamp_indirect > 0 && max3(contrib) > c->st->clamp_indirect)
        contrib = sp_v3_scale(contrib, c->st->clamp_indirect / max3(contrib));
    pt->L = sp_v3_add(pt->L, contrib);
}

/* The segment escaped: background, or environment (MIS-weighted against NEE). */
static void path_miss(const render_ctx *c, path *pt)
{
    const rt_settings *st = c->st;
    sp_v3 Le;
    float epdf = 0;
    if (pt->depth == 0 && pt->passes == 0 && st->background != RT_BG_ENV)
        Le = st->background == RT_BG_COLOR ? v3(st->bg_color[0], st->bg_color[1], st->bg_color[2]) : v3(0, 0, 0);
    else if (!pt->nonspec) /* seen by the camera, directly or in a mirror: smooth */
        Le = sp_v3_scale(rt_env_lookup_smooth(c->env, sp_m3_apply(c->env_rot_inv, pt->d)), c->env_scale);
    else
        Le = env_radiance_pdf(c, pt->d, &epdf);
    float w = 1.0f;
    if (!pt->prev_delta) {
        if (st->strategy == RT_STRATEGY_MIS) w = power_heuristic(pt->prev_pdf, epdf);
        else if (st->strategy == RT_STRATEGY_LIGHT_ONLY) w = 0.0f;
    }
    path_add(c, pt, sp_v3_scale(Le, w));
}

/* Next-event estimation of the environment: one importance-sampled direction, a shadow ray. */
static void path_nee_env(const render_ctx *c, path *pt, const surf *sf, const rt_bsdf *b, sp_v3 wo,
                         rt_sampler *smp)
{
    /* (row, column) stratified together; the alias coins in a second pair */
    float ul[4];
    rt_sampler_2d(smp, &ul[0], &ul[2]);
    rt_sampler_2d(smp, &ul[1], &ul[3]);
    sp_v3 ld;
    float lpdf;
    sp_v3 Le = rt_env_sample(c->env, ul, &ld, &lpdf);
    ld = sp_m3_apply(c->env_rot, ld);
    if (!(lpdf > 0)) return;
    float bpdf;
    sp_v3 f = rt_bsdf_eval(b, wo, ld, &bpdf);
    if (!(max3(f) > 0)) return;
    sp_v3 so;
    float sn;
    spawn(sf, ld, &so, &sn);
    pt->shadow++;
    if (occluded(c->s, so, ld, sn, INFINITY) || (c->s->nlights && rt_lights_block(c->s, so, ld, sn, INFINITY))) return;
    float w = c->st->strategy == RT_STRATEGY_MIS ? power_heuristic(lpdf, bpdf) : 1.0f;
    path_add(c, pt, sp_v3_scale(sp_v3_mul(f, Le), c->env_scale * w / lpdf));
}

/* Next-event estimation of the distant key light (a delta light: no MIS, no clamp). */
static void path_nee_key(const render_ctx *c, path *pt, const surf *sf, const rt_bsdf *b, sp_v3 wo)
{
    float bpdf;
    sp_v3 f = rt_bsdf_eval(b, wo, c->key_dir, &bpdf);
    if (!(max3(f) > 0)) return;
    sp_v3 so;
    float sn;
    spawn(sf, c->key_dir, &so, &sn);
    pt->shadow++;
    if (!occluded(c->s, so, c->key_dir, sn, INFINITY) && !(c->s->nlights && rt_lights_block(c->s, so, c->key_dir, sn, INFINITY)))
        pt->L = sp_v3_add(pt->L, sp_v3_mul(pt->beta, sp_v3_mul(f, c->key_E)));
}

/* ---- analytic lights (rt_light.h) ---- */

/* MIS weight of emission found by the path's BSDF-sampled segment whose light pdf is lpdf. */
static float light_hit_weight(const render_ctx *c, const path *pt, float lpdf)
{
    if (pt->prev_delta) return 1.0f;
    if (c->st->strategy == RT_STRATEGY_LIGHT_ONLY) return 0.0f;
    if (c->st->strategy == RT_STRATEGY_BSDF_ONLY) return 1.0f;
    return power_heuristic(pt->prev_pdf, lpdf / (float)c->s->nlights);
}

/* Emission along the segment about to be shaded (h: its closest Embree hit): an area light in
 * front of h ends the path (returns 1); a segment that escapes adds the distant lights it sees
 * (returns 0, the environment follows in path_miss). */
static int path_lights_hit(const render_ctx *c, path *pt, const hit *h)
{
    const rt_scene *s = c->s;
    float t, lpdf;
    sp_v3 Le;
    if (rt_lights_hit(s, pt->o, pt->d, pt->tnear, h->valid ? h->t : INFINITY, &t, &Le, &lpdf) >= 0) {
        if (max3(Le) > 0) path_add(c, pt, sp_v3_scale(Le, light_hit_weight(c, pt, lpdf)));
        return 1;
    }
    if (h->valid) return 0;
    if (pt->depth == 0 && pt->passes == 0 && c->st->background != RT_BG_ENV) return 0;
    for (int i = 0; i < s->nlights; i++) {
        if (s->lights[i].type != RT_LIGHT_DISTANT) continue;
        sp_v3 Ld = rt_light_distant_eval(&s->lights[i], pt->d, &lpdf);
        if (max3(Ld) > 0) path_add(c, pt, sp_v3_scale(Ld, light_hit_weight(c, pt, lpdf)));
    }
    return 0;
}

/* Next-event estimation of the analytic lights: one light chosen uniformly, one point on it,
 * a shadow ray (blocked by geometry and by the other area lights), MIS against the BSDF. */
static void path_nee_lights(const render_ctx *c, path *pt, const surf *sf, const rt_bsdf *b, sp_v3 wo,
                            rt_sampler *smp)
{
    const rt_scene *s = c->s;
    float u0, u1, u2, u3;
    rt_sampler_2d(smp, &u0, &u1);
    rt_sampler_2d(smp, &u2, &u3);
    (void)u3;
    int li = (int)(u2 * (float)s->nlights);
    if (li >= s->nlights) li = s->nlights - 1;
    sp_v3 wi;
    float dist, lpdf;
    sp_v3 Le = rt_light_sample(&s->lights[li], sf->p, u0, u1, &wi, &dist, &lpdf);
    if (!(lpdf > 0) || !(max3(Le) > 0)) return;
    lpdf /= (float)s->nlights;
    float bpdf;
    sp_v3 f = rt_bsdf_eval(b, wo, wi, &bpdf);
    if (!(max3(f) > 0)) return;
    sp_v3 so;
    float sn;
    spawn(sf, wi, &so, &sn);
    float tmax = isfinite(dist) ? dist * (1.0f - 1e-4f) : INFINITY;
    pt->shadow++;
    if (occluded(s, so, wi, sn, tmax) || rt_lights_block(s, so, wi, sn, tmax)) return;
    float w = c->st->strategy == RT_STRATEGY_MIS ? power_heuristic(lpdf, bpdf) : 1.0f;
    path_add(c, pt, sp_v3_scale(sp_v3_mul(f, Le), w / lpdf));
}

/* BSDF sampling of the next direction, Russian roulette; 0 ends the path. */
static int path_continue(const render_ctx *c, path *pt, const surf *sf, const rt_bsdf *b, sp_v3 wo,
                         rt_sampler *smp)
{
    /* the direction pair stratified together; lobe choice and the hair's 4th number */
    float u[4];
    rt_sampler_2d(smp, &u[1], &u[2]);
    rt_sampler_2d(smp, &u[0], &u[3]);
    sp_v3 wi, wt;
    float pdf;
    int delta;
    if (!rt_bsdf_sample(b, wo, u, &wi, &wt, &pdf, &delta)) return 0;
    if (!finite3(wt) || max3(wt) <= 0) return 0;
    pt->beta = sp_v3_mul(pt->beta, wt);
    pt->prev_delta = delta;
    pt->prev_pdf = pdf;
    if (!delta) pt->nonspec = 1;
    pt->depth++;
    int kmax = c->st->hair_bounces == 0 ? RT_HAIR_BOUNCES_DEFAULT : c->st->hair_bounces;
    int rr = pt->depth >= c->st->rr_depth;
    /* from the K-th hair bounce on, roulette whatever the depth (rt.h, hair_bounces) */
    if (b->kind == RT_BSDF_HAIR && kmax > 0 && ++pt->hair >= kmax) rr = 1;
    if (rr) {
        float q = max3(pt->beta);
        q = q > 0.95f ? 0.95f : q;
        if (sp_rng_f01(&smp->rng) >= q) return 0;
        pt->beta = sp_v3_scale(pt->beta, 1.0f / q);
    }
    spawn(sf, wi, &pt->o, &pt->tnear);
    pt->d = wi;
    pt->passes = 0;
    return 1;
}

/* Per-pixel sums of the path samples. */
typedef struct pixel_sums {
    sp_v3 rgb, albedo, normal;
    float hits, aovhits;
    int curves; /* camera rays whose first hit is a curve (hair) */
} pixel_sums;

/* Traces camera sample k of pixel pix (a path from the camera through (px + jx, py + jy)). */
static void trace_sample(const render_ctx *c, int px, int py, size_t pix, int k, pixel_sums *ps,
                         uint64_t *nrays, uint64_t *nshadow)
{
    const rt_settings *st = c->st;
    rt_sampler smp = rt_sampler_make(st->seed, pix, (uint32_t)k);
    float jx, jy;
    rt_sampler_2d(&smp, &jx, &jy);
    path pt;
    memset(&pt, 0, sizeof pt);
    pt.o = c->cam_o;
    pt.d = sp_v3_norm(cam_dir(c->cam, (float)px + jx, (float)py + jy));
    if (cam_lens_on(c->cam) || cam_motion_on(c->cam))
        cam_ray(c->cam, c->cam_o, (float)px + jx, (float)py + jy, &smp, &pt.o, &pt.d);
    pt.L = v3(0, 0, 0);
    pt.beta = v3(1, 1, 1);
    pt.prev_delta = 1;
    int aov_done = 0;
    for (;;) {
        hit h = trace(c->s, pt.o, pt.d, pt.tnear, INFINITY);
        pt.rays++;
        if (c->s->nlights && path_lights_hit(c, &pt, &h)) break;
        if (!h.valid) {
            path_miss(c, &pt);
            break;
        }
        if (pt.depth == 0 && pt.passes == 0) {
            ps->hits += 1.0f;
            if (c->s->geoms[h.geom].kind == RT_GEOM_CURVES) ps->curves++;
        }
        surf sf;
        surf_from_hit(c->s, &h, pt.o, pt.d, &sf);
        sp_v3 wo = sp_v3_scale(pt.d, -1.0f);
        /* Dielectrics after a non-specular vertex are crossed straight ("caustics off"). */
        if (sf.m->type == RT_MAT_DIELECTRIC && pt.nonspec) {
            if (++pt.passes > MAX_PASS) break;
            spawn(&sf, pt.d, &pt.o, &pt.tnear);
            continue;
        }
        rt_bsdf b;
        sp_v3 an;
        sp_v3 alb = setup_bsdf(&sf, wo, &b, &an);
        if (!aov_done && !(sf.m->flags & RT_MATF_AOV_TRANSPARENT)) {
            aov_done = 1;
            ps->aovhits += 1.0f;
            ps->albedo = sp_v3_add(ps->albedo, alb);
            ps->normal = sp_v3_add(ps->normal, an);
        }
        if (pt.depth >= st->max_depth) break;
        if (!rt_bsdf_is_delta(&b) && st->strategy != RT_STRATEGY_BSDF_ONLY)
            path_nee_env(c, &pt, &sf, &b, wo, &smp);
        if (!rt_bsdf_is_delta(&b) && c->key_on) path_nee_key(c, &pt, &sf, &b, wo);
        if (!rt_bsdf_is_delta(&b) && c->s->nlights && st->strategy != RT_STRATEGY_BSDF_ONLY)
            path_nee_lights(c, &pt, &sf, &b, wo, &smp);
        if (!path_continue(c, &pt, &sf, &b, wo, &smp)) break;
    }
    if (finite3(pt.L)) ps->rgb = sp_v3_add(ps->rgb, pt.L);
    *nrays += pt.rays;
    *nshadow += pt.shadow;
}

static void shade_pixel(const render_ctx *c, int px, int py, int thread)
{
    uint64_t nrays = 0, nshadow = 0;
    const rt_settings *st = c->st;
    size_t pix = (size_t)py * (size_t)c->cam->width + (size_t)px;
    pixel_sums ps;
    memset(&ps, 0, sizeof ps);
    ps.rgb = ps.albedo = ps.normal = v3(0, 0, 0);
    /* Each sample is traced into zeroed sums and then added, which gives the same floats as
     * adding into ps directly (0 + x = x), so the fixed-spp bytes are those of before. The
     * luminance's running mean and variance (Welford, in double) feed the adaptive stop and the
     * frame's variance plane. */
    double mean = 0, m2 = 0;
    int ns = 0, nmin = st->spp < 8 ? st->spp : (st->spp / 8 > 8 ? st->spp / 8 : 8);
    if (nmin > st->spp) nmin = st->spp;
    while (ns < st->spp) {
        pixel_sums one;
        memset(&one, 0, sizeof one);
        one.rgb = one.albedo = one.normal = v3(0, 0, 0);
        trace_sample(c, px, py, pix, ns, &one, &nrays, &nshadow);
        ps.rgb = sp_v3_add(ps.rgb, one.rgb);
        ps.albedo = sp_v3_add(ps.albedo, one.albedo);
        ps.normal = sp_v3_add(ps.normal, one.normal);
        ps.hits += one.hits;
        ps.aovhits += one.aovhits;
        ps.curves += one.curves;
        ns++;
        double y = 0.2126 * one.rgb.x + 0.7152 * one.rgb.y + 0.0722 * one.rgb.z, dy = y - mean;
        mean += dy / ns;
        m2 += dy * (y - mean);
        /* Pixels that see hair take at least half the samples: a few bright fibres among dark
         * ones are rare events, so runs of alike samples make the error estimate ~0 too early
         * (light hair then keeps dark specks: the "glitter" of grey beards) */
        if (st->noise_threshold > 0 && ns >= (ps.curves ? (nmin > st->spp / 2 ? nmin : st->spp / 2) : nmin) &&
            (ns & 3) == 0) {
            /* standard error of the mean luminance times the slope of a 1/2.2 display curve
             * at the mean (floored: black pixels would have an infinite slope) */
            double se = sqrt(m2 / (ns - 1) / ns);
            double slope = 0.4545 * pow(mean > 0.005 ? mean : 0.005, -0.5455);
            if (se * slope < (double)st->noise_threshold) break;
        }
    }
    c->out->variance[pix] = ns > 1 ? (float)(m2 / (ns - 1) / ns) : 0.0f;
    c->out->samples[pix] = (uint32_t)ns;
    c->count[thread].rays += nrays;
    c->count[thread].shadow += nshadow;
    float inv = 1.0f / (float)ns;
    c->out->rgb[3 * pix + 0] = ps.rgb.x * inv;
    c->out->rgb[3 * pix + 1] = ps.rgb.y * inv;
    c->out->rgb[3 * pix + 2] = ps.rgb.z * inv;
    c->out->alpha[pix] = ps.hits * inv;
    if (ps.aovhits > 0) {
        c->out->albedo[3 * pix + 0] = ps.albedo.x / ps.aovhits;
        c->out->albedo[3 * pix + 1] = ps.albedo.y / ps.aovhits;
        c->out->albedo[3 * pix + 2] = ps.albedo.z / ps.aovhits;
        sp_v3 n = sp_v3_norm(ps.normal);
        c->out->normal[3 * pix + 0] = n.x;
        c->out->normal[3 * pix + 1] = n.y;
        c->out->normal[3 * pix + 2] = n.z;
    } else {
        memset(c->out->albedo + 3 * pix, 0, 3 * sizeof(float));
        memset(c->out->normal + 3 * pix, 0, 3 * sizeof(float));
    }
}

/* First hit along a ray from the camera centre that is not AOV_TRANSPARENT, up to tfar. */
static hit first_opaque(const rt_scene *s, sp_v3 o, sp_v3 d, float tfar)
{
    float tnear = 0;
    for (int i = 0; i < MAX_PASS; i++) {
        hit h = trace(s, o, d, tnear, tfar);
        if (!h.valid) return h;
        const rt_geom *g = &s->geoms[h.geom];
        if (!(s->mats[g->prim_material[h.prim]].flags & RT_MATF_AOV_TRANSPARENT)) return h;
        tnear = nextafterf(h.t, INFINITY) * (1.0f + 1e-6f);
    }
    hit none;
    memset(&none, 0, sizeof none);
    return none;
}

static void center_aovs(const render_ctx *c, int px, int py)
{
    const rt_camera *cam = c->cam;
    size_t pix = (size_t)py * (size_t)cam->width + (size_t)px;
    sp_v3 d = cam_dir(cam, (float)px + 0.5f, (float)py + 0.5f); /* camera z = 1: t is depth */
    hit h = first_opaque(c->s, c->cam_o, d, INFINITY);
    float *tm = c->out->tmpl + 3 * pix;
    if (!h.valid) {
        c->out->depth[pix] = 0;
        tm[0] = tm[1] = tm[2] = 0;
        c->out->label[pix] = 0;
        return;
    }
    const rt_geom *g = &c->s->geoms[h.geom];
    c->out->depth[pix] = h.t;
    c->out->label[pix] = g->prim_label[h.prim];
    if (g->kind == RT_GEOM_MESH && g->attrib) {
        const uint32_t *tri = g->tris + 3 * h.prim;
        float b0 = 1.0f - h.u - h.v, b1 = h.u, b2 = h.v;
        for (unsigned k = 0; k < 3; k++)
            tm[k] = b0 * g->attrib[3 * tri[0] + k] + b1 * g->attrib[3 * tri[1] + k] + b2 * g->attrib[3 * tri[2] + k];
    } else if (g->kind == RT_GEOM_CURVES && g->seg_attrib) {
        for (unsigned k = 0; k < 3; k++) tm[k] = g->seg_attrib[3 * h.prim + k];
    } else {
        tm[0] = tm[1] = tm[2] = 0;
    }
}

static void render_tile(void *ctx, int item, int thread)
{
    const render_ctx *c = ctx;
    int tx = item % c->tiles_x, ty = item / c->tiles_x;
    int x0 = tx * TILE, y0 = ty * TILE;
    int x1 = x0 + TILE < c->cam->width ? x0 + TILE : c->cam->width;
    int y1 = y0 + TILE < c->cam->height ? y0 + TILE : c->cam->height;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            shade_pixel(c, x, y, thread);
            center_aovs(c, x, y);
            c->count[thread].rays++;
        }
    if (c->st->progress) c->st->progress(c->st->progress_user, ++*c->tiles_done, c->ntiles);
}

int rt_render(rt_scene *scene, const rt_camera *cam, const rt_env *env, const rt_settings *st,
              rt_frame *out, sp_err *err)
{
    if (!scene || !cam || !env || !st || !out) return sp_err_set(err, "rt_render: NULL argument");
    if (!scene->committed) return sp_err_set(err, "rt_render: scene not committed (call rt_scene_commit)");
    if (cam->width != out->width || cam->height != out->height)
        return sp_err_set(err, "rt_render: frame is %dx%d but camera is %dx%d", out->width, out->height,
                          cam->width, cam->height);
    if (!(cam->fx > 0) || !(cam->fy > 0)) return sp_err_set(err, "rt_render: focal lengths must be > 0");
    if (st->spp < 1 || st->max_depth < 0) return sp_err_set(err, "rt_render: spp must be >= 1, max_depth >= 0");
    if (!(st->noise_threshold >= 0) || !isfinite(st->noise_threshold))
        return sp_err_set(err, "rt_render: noise_threshold must be a finite number >= 0 (got %g)",
                          (double)st->noise_threshold);
    render_ctx c;
    memset(&c, 0, sizeof c);
    c.s = scene;
    c.cam = cam;
    c.env = env;
    c.st = st;
    c.out = out;
    c.cam_o = cam_center(cam);
    c.env_scale = exp2f(st->env_exposure_ev);
    c.env_rot = sp_m3_rot_y(st->env_rotation_deg * SP_DEG2RAD);
    c.env_rot_inv = sp_m3_transpose(c.env_rot);
    sp_v3 E = v3(st->key_irradiance[0], st->key_irradiance[1], st->key_irradiance[2]);
    sp_v3 kd = v3(st->key_dir[0], st->key_dir[1], st->key_dir[2]);
    c.key_on = max3(E) > 0 && sp_v3_len(kd) > 0;
    c.key_dir = sp_v3_norm(kd);
    c.key_E = E;
    c.tiles_x = (cam->width + TILE - 1) / TILE;
    int tiles_y = (cam->height + TILE - 1) / TILE;
    c.ntiles = c.tiles_x * tiles_y;
    _Atomic int tiles_done = 0;
    c.tiles_done = &tiles_done;
    c.count = calloc((size_t)scene->dev->pool.nthreads, sizeof *c.count);
    if (!c.count) return sp_err_set(err, "rt_render: out of memory");
    rt_pool_run(&scene->dev->pool, c.ntiles, render_tile, &c);
    out->rays = out->shadow_rays = 0;
    for (int i = 0; i < scene->dev->pool.nthreads; i++) {
        out->rays += c.count[i].rays + c.count[i].shadow;
        out->shadow_rays += c.count[i].shadow;
    }
    free(c.count);
    return 0;
}

enum rt_vis rt_visibility(rt_scene *scene, const rt_camera *cam, const float p[3], float eps,
                          uint16_t *occluder_label)
{
    if (occluder_label) *occluder_label = 0;
    float u, v, z;
    if (!rt_camera_project(cam, p, &u, &v, &z)) return RT_OUTSIDE_FRAME;
    if (!(u >= 0 && v >= 0 && u < (float)cam->width && v < (float)cam->height)) return RT_OUTSIDE_FRAME;
    sp_v3 o = cam_center(cam);
    sp_v3 d = sp_v3_sub(v3(p[0], p[1], p[2]), o);
    float dist = sp_v3_len(d);
    if (!(dist > eps)) return RT_VISIBLE;
    float tfar = 1.0f - eps / dist; /* in units of d */
    hit h = first_opaque(scene, o, d, tfar);
    if (!h.valid) return RT_VISIBLE;
    if (occluder_label) *occluder_label = scene->geoms[h.geom].prim_label[h.prim];
    return RT_OCCLUDED;
}
