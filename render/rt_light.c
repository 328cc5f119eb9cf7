/* rt_light: analytic rectangle, sphere and distant-disc lights (see rt_light.h and rt.h).
 * Intersections are analytic (a handful of lights per scene: a loop per ray is cheaper than
 * a second Embree scene), in double where cancellation matters (the sphere's quadratic). */
#include "rt_light.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static sp_v3 v3a(const float a[3]) { return sp_v3_make(a[0], a[1], a[2]); }

int rt_scene_light_count(const rt_scene *s) { return s ? s->nlights : 0; }

float rt_light_distant_radiance(float irradiance, float half_angle_deg)
{
    float sa = sinf(half_angle_deg * SP_DEG2RAD);
    return sa > 0 ? irradiance / (SP_PI * sa * sa) : 0.0f;
}

int rt_scene_add_light(rt_scene *s, const rt_light_desc *d, sp_err *err)
{
    if (!s || !d) return sp_err_set(err, "rt_scene_add_light: NULL argument");
    for (int k = 0; k < 3; k++)
        if (!(isfinite(d->radiance[k]) && d->radiance[k] >= 0))
            return sp_err_set(err, "rt_scene_add_light: radiance must be finite and >= 0 (got %g %g %g)",
                              (double)d->radiance[0], (double)d->radiance[1], (double)d->radiance[2]);
    rt_light l;
    memset(&l, 0, sizeof l);
    l.type = d->type;
    l.L = v3a(d->radiance);
    l.p = v3a(d->position);
    l.two_sided = d->two_sided != 0;
    switch (d->type) {
    case RT_LIGHT_RECT: {
        l.u = v3a(d->u);
        l.v = v3a(d->v);
        sp_v3 c = sp_v3_cross(l.u, l.v);
        float a = sp_v3_len(c);
        if (!(a > 1e-12f) || !isfinite(a))
            return sp_err_set(err, "rt_scene_add_light: a rectangle needs two non-parallel finite half edges");
        l.n = sp_v3_scale(c, 1.0f / a);
        l.area = 4.0f * a;
        break;
    }
    case RT_LIGHT_SPHERE:
        if (!(d->radius > 0) || !isfinite(d->radius))
            return sp_err_set(err, "rt_scene_add_light: a sphere needs a radius > 0 (got %g)", (double)d->radius);
        l.r = d->radius;
        break;
    case RT_LIGHT_DISTANT: {
        sp_v3 dir = v3a(d->direction);
        if (!(sp_v3_len(dir) > 0) || !(d->half_angle_deg > 0 && d->half_angle_deg <= 30))
            return sp_err_set(err, "rt_scene_add_light: a distant light needs a direction and a half angle in "
                                   "(0, 30] degrees (got %g)", (double)d->half_angle_deg);
        l.dir = sp_v3_norm(dir);
        l.cos_max = cosf(d->half_angle_deg * SP_DEG2RAD);
        break;
    }
    default:
        return sp_err_set(err, "rt_scene_add_light: unknown light type %d", (int)d->type);
    }
    if (s->nlights == s->caplights) {
        int cap = s->caplights ? 2 * s->caplights : 4;
        rt_light *nl = realloc(s->lights, (size_t)cap * sizeof *nl);
        if (!nl) return sp_err_set(err, "rt_scene_add_light: out of memory");
        s->lights = nl;
        s->caplights = cap;
    }
    s->lights[s->nlights] = l;
    return s->nlights++;
}

/* Ray-rectangle: t and the (a, b) coordinates, or 0. */
static int rect_hit(const rt_light *l, sp_v3 o, sp_v3 d, float tnear, float tfar, float *t)
{
    float dn = sp_v3_dot(d, l->n);
    if (fabsf(dn) < 1e-12f) return 0;
    float tt = sp_v3_dot(sp_v3_sub(l->p, o), l->n) / dn;
    if (!(tt > tnear && tt < tfar)) return 0;
    sp_v3 q = sp_v3_sub(sp_v3_add(o, sp_v3_scale(d, tt)), l->p);
    /* solve q = a u + b v in the plane (u, v need not be orthogonal) */
    float uu = sp_v3_dot(l->u, l->u), uv = sp_v3_dot(l->u, l->v), vv = sp_v3_dot(l->v, l->v);
    float qu = sp_v3_dot(q, l->u), qv = sp_v3_dot(q, l->v);
    float det = uu * vv - uv * uv;
    float a = (qu * vv - qv * uv) / det, b = (qv * uu - qu * uv) / det;
    if (fabsf(a) > 1.0f || fabsf(b) > 1.0f) return 0;
    *t = tt;
    return 1;
}

static int sphere_hit(const rt_light *l, sp_v3 o, sp_v3 d, float tnear, float tfar, float *t)
{
    double ox = (double)o.x - l->p.x, oy = (double)o.y - l->p.y, oz = (double)o.z - l->p.z;
    double b = ox * d.x + oy * d.y + oz * d.z;
    double c = ox * ox + oy * oy + oz * oz - (double)l->r * l->r;
    double disc = b * b - c;
    if (disc < 0) return 0;
    double sq = sqrt(disc);
    double t0 = -b - sq, t1 = -b + sq;
    if (t0 > tnear && t0 < tfar) { *t = (float)t0; return 1; }
    if (t1 > tnear && t1 < tfar) { *t = (float)t1; return 1; }
    return 0;
}

static float sphere_cone_pdf(const rt_light *l, sp_v3 x, float *cos_max)
{
    sp_v3 dc = sp_v3_sub(l->p, x);
    float d2 = sp_v3_dot(dc, dc), r2 = l->r * l->r;
    if (d2 <= r2 * 1.0001f) return 0.0f; /* inside (or on) the sphere: not sampled */
    float s2 = r2 / d2;
    /* 1 - cos theta_max without cancellation for small spheres */
    float one_minus = s2 < 1e-3f ? 0.5f * s2 + 0.125f * s2 * s2 : 1.0f - sqrtf(1.0f - s2);
    if (cos_max) *cos_max = 1.0f - one_minus;
    return 1.0f / (2.0f * SP_PI * one_minus);
}

static float cone_one_minus(float cos_max) { return 1.0f - cos_max; }

int rt_lights_hit(const rt_scene *s, sp_v3 o, sp_v3 d, float tnear, float tfar, float *t, sp_v3 *Le,
                  float *pdf)
{
    int best = -1;
    float tb = tfar;
    for (int i = 0; i < s->nlights; i++) {
        const rt_light *l = &s->lights[i];
        float tt;
        if (l->type == RT_LIGHT_RECT ? rect_hit(l, o, d, tnear, tb, &tt)
                                     : (l->type == RT_LIGHT_SPHERE && sphere_hit(l, o, d, tnear, tb, &tt))) {
            best = i;
            tb = tt;
        }
    }
    if (best < 0) return -1;
    const rt_light *l = &s->lights[best];
    *t = tb;
    if (l->type == RT_LIGHT_RECT) {
        float cs = -sp_v3_dot(d, l->n);
        if (cs <= 0 && !l->two_sided) {
            *Le = sp_v3_make(0, 0, 0);
            *pdf = 0;
        } else {
            *Le = l->L;
            *pdf = tb * tb / (l->area * fabsf(cs));
        }
    } else {
        *Le = l->L;
        *pdf = sphere_cone_pdf(l, o, NULL);
    }
    return best;
}

int rt_lights_block(const rt_scene *s, sp_v3 o, sp_v3 d, float tnear, float tfar)
{
    for (int i = 0; i < s->nlights; i++) {
        const rt_light *l = &s->lights[i];
        float tt;
        if (l->type == RT_LIGHT_RECT && rect_hit(l, o, d, tnear, tfar, &tt)) return 1;
        if (l->type == RT_LIGHT_SPHERE && sphere_hit(l, o, d, tnear, tfar, &tt)) return 1;
    }
    return 0;
}

sp_v3 rt_light_distant_eval(const rt_light *l, sp_v3 d, float *pdf)
{
    if (l->type != RT_LIGHT_DISTANT || sp_v3_dot(d, l->dir) < l->cos_max) {
        *pdf = 0;
        return sp_v3_make(0, 0, 0);
    }
    *pdf = 1.0f / (2.0f * SP_PI * cone_one_minus(l->cos_max));
    return l->L;
}

/* A unit direction inside the cone of axis w and cos half-angle cos_max (uniform in solid angle). */
static sp_v3 cone_dir(sp_v3 w, float one_minus, float u0, float u1)
{
    float ct = 1.0f - u0 * one_minus;
    float st = sqrtf(fmaxf(0.0f, 1.0f - ct * ct));
    float phi = 2.0f * SP_PI * u1;
    sp_v3 t, b;
    sp_basis(w, &t, &b);
    return sp_v3_norm(sp_v3_add(sp_v3_scale(w, ct), sp_v3_add(sp_v3_scale(t, st * cosf(phi)), sp_v3_scale(b, st * sinf(phi)))));
}

sp_v3 rt_light_sample(const rt_light *l, sp_v3 x, float u0, float u1, sp_v3 *wi, float *dist, float *pdf)
{
    sp_v3 zero = sp_v3_make(0, 0, 0);
    *pdf = 0;
    *dist = 0;
    if (l->type == RT_LIGHT_DISTANT) {
        *wi = cone_dir(l->dir, cone_one_minus(l->cos_max), u0, u1);
        *dist = INFINITY;
        *pdf = 1.0f / (2.0f * SP_PI * cone_one_minus(l->cos_max));
        return l->L;
    }
    if (l->type == RT_LIGHT_SPHERE) {
        float cos_max;
        float p = sphere_cone_pdf(l, x, &cos_max);
        if (!(p > 0)) return zero;
        sp_v3 w = sp_v3_norm(sp_v3_sub(l->p, x));
        *wi = cone_dir(w, 1.0f - cos_max, u0, u1);
        float t;
        if (!sphere_hit(l, x, *wi, 0.0f, INFINITY, &t)) {
            /* grazing the silhouette (rounding): the closest point of the ray to the centre */
            t = sp_v3_dot(sp_v3_sub(l->p, x), *wi);
        }
        *dist = t;
        *pdf = p;
        return l->L;
    }
    /* RECT: uniform by area */
    sp_v3 q = sp_v3_add(l->p, sp_v3_add(sp_v3_scale(l->u, 2.0f * u0 - 1.0f), sp_v3_scale(l->v, 2.0f * u1 - 1.0f)));
    sp_v3 dv = sp_v3_sub(q, x);
    float d2 = sp_v3_dot(dv, dv);
    if (!(d2 > 0)) return zero;
    float dd = sqrtf(d2);
    *wi = sp_v3_scale(dv, 1.0f / dd);
    float cs = -sp_v3_dot(*wi, l->n);
    if (cs <= 0 && !l->two_sided) return zero;
    if (fabsf(cs) < 1e-7f) return zero;
    *dist = dd;
    *pdf = d2 / (l->area * fabsf(cs));
    return l->L;
}
