/* rt_bsdf: evaluation, sampling and pdf of the layered, dielectric and hair models
 * (see rt_bsdf.h for the models and conventions).
 *
 * Specular lobes are GGX (Trowbridge-Reitz) with the height-correlated Smith term, sampled from
 * the distribution of visible normals (Heitz 2018), whose pdf is G1(wo) D(m) / (4 cos_o). The
 * lobes of a layered BSDF are chosen by one random number with probabilities from their
 * estimated reflectance at wo, and the returned pdf is the mixture of all lobes' pdfs (the
 * one-sample MIS of Veach), so eval/pdf agree with sample whatever lobe produced wi. */
#include <math.h>

#include "rt_bsdf.h"

static inline float clampf(float x, float a, float b) { return x < a ? a : (x > b ? b : x); }
static inline float maxf(float a, float b) { return a > b ? a : b; }

float rt_fresnel_dielectric(float cos_i, float eta)
{
    if (cos_i < 0) { eta = 1.0f / eta; cos_i = -cos_i; }
    float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) return 1.0f;
    float cos_t = sqrtf(1.0f - sin2_t);
    float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5f * (rs * rs + rp * rp);
}

static inline float schlick(float f0, float c)
{
    float m = clampf(1.0f - c, 0.0f, 1.0f), m2 = m * m;
    return f0 + (1.0f - f0) * m2 * m2 * m;
}

static inline sp_v3 to_local(const rt_bsdf *b, sp_v3 w)
{
    return sp_v3_make(sp_v3_dot(w, b->t), sp_v3_dot(w, b->b), sp_v3_dot(w, b->n));
}
static inline sp_v3 to_world(const rt_bsdf *b, sp_v3 w)
{
    return sp_v3_add(sp_v3_add(sp_v3_scale(b->t, w.x), sp_v3_scale(b->b, w.y)), sp_v3_scale(b->n, w.z));
}

/* ---- GGX ---- */

static inline float ggx_d(float a2, float cos_m)
{
    float c2 = cos_m * cos_m, d = c2 * (a2 - 1.0f) + 1.0f;
    return a2 / (SP_PI * d * d);
}
static inline float ggx_lambda(float a2, float cos_w)
{
    float c2 = cos_w * cos_w;
    if (c2 >= 1.0f) return 0.0f;
    float t2 = (1.0f - c2) / maxf(c2, 1e-12f);
    return 0.5f * (-1.0f + sqrtf(1.0f + a2 * t2));
}

/* VNDF sample of a microfacet normal for local wo (wo.z > 0), isotropic alpha. */
static sp_v3 ggx_sample_vndf(float alpha, sp_v3 wo, float u1, float u2)
{
    sp_v3 vh = sp_v3_norm(sp_v3_make(alpha * wo.x, alpha * wo.y, wo.z));
    float lensq = vh.x * vh.x + vh.y * vh.y;
    sp_v3 t1 = lensq > 1e-12f ? sp_v3_scale(sp_v3_make(-vh.y, vh.x, 0), 1.0f / sqrtf(lensq))
                              : sp_v3_make(1, 0, 0);
    sp_v3 t2 = sp_v3_cross(vh, t1);
    float r = sqrtf(u1), phi = 2.0f * SP_PI * u2;
    float p1 = r * cosf(phi), p2 = r * sinf(phi);
    float s = 0.5f * (1.0f + vh.z);
    p2 = (1.0f - s) * sqrtf(maxf(0.0f, 1.0f - p1 * p1)) + s * p2;
    sp_v3 nh = sp_v3_add(sp_v3_add(sp_v3_scale(t1, p1), sp_v3_scale(t2, p2)),
                         sp_v3_scale(vh, sqrtf(maxf(0.0f, 1.0f - p1 * p1 - p2 * p2))));
    return sp_v3_norm(sp_v3_make(alpha * nh.x, alpha * nh.y, maxf(1e-6f, nh.z)));
}

/* f cos_i of one GGX lobe (without Fresnel) and its VNDF pdf; local directions. */
static float ggx_eval(float alpha, sp_v3 wo, sp_v3 wi, float *pdf)
{
    *pdf = 0;
    if (wo.z <= 0 || wi.z <= 0) return 0;
    sp_v3 m = sp_v3_add(wo, wi);
    float ml = sp_v3_len(m);
    if (ml < 1e-8f) return 0;
    m = sp_v3_scale(m, 1.0f / ml);
    float a2 = maxf(alpha * alpha, 1e-8f);
    float d = ggx_d(a2, m.z);
    float lo = ggx_lambda(a2, wo.z), li = ggx_lambda(a2, wi.z);
    *pdf = d / (1.0f + lo) / (4.0f * wo.z);
    return d / (1.0f + lo + li) / (4.0f * wo.z);
}

/* ---- layered ---- */

void rt_bsdf_layered_from_material(rt_bsdf *b, const rt_material *m, sp_v3 albedo, float rough)
{
    /* DIFFUSE (and HAIR on a mesh) is the layered model with every option off. */
    int layered = m->type == RT_MAT_LAYERED;
    b->kind = RT_BSDF_LAYERED;
    b->diffuse = albedo;
    b->tint = sp_v3_make(m->grazing_tint[0], m->grazing_tint[1], m->grazing_tint[2]);
    b->tint_strength = layered ? m->grazing_strength : 0.0f;
    float r1 = clampf(rough, 0.02f, 1.0f);
    b->alpha1 = r1 * r1;
    float r2 = clampf(m->roughness2, 0.02f, 1.0f);
    b->alpha2 = r2 * r2;
    b->mix2 = layered ? clampf(m->lobe_mix, 0.0f, 1.0f) : 0.0f;
    float e = m->ior > 0 ? m->ior : 1.45f;
    b->f0 = ((e - 1.0f) / (e + 1.0f)) * ((e - 1.0f) / (e + 1.0f));
    b->spec = layered ? clampf(m->specular, 0.0f, 1.0f) : 0.0f;
}

static inline float tint_ch(float strength, float tint, float c)
{
    return 1.0f - strength * (1.0f - tint) * (1.0f - clampf(c, 0.0f, 1.0f));
}

static float layered_pspec(const rt_bsdf *b, float cos_o)
{
    if (b->spec <= 0) return 0;
    float ws = b->spec * schlick(b->f0, cos_o);
    float kd = (b->diffuse.x + b->diffuse.y + b->diffuse.z) / 3.0f * (1.0f - ws);
    float p = ws / maxf(ws + kd, 1e-6f);
    return clampf(p, 0.1f, 0.9f);
}

static sp_v3 layered_eval(const rt_bsdf *b, sp_v3 wo, sp_v3 wi, float *pdf)
{
    *pdf = 0;
    sp_v3 zero = sp_v3_make(0, 0, 0);
    if (wo.z <= 0 || wi.z <= 0) return zero;
    float ps = layered_pspec(b, wo.z);
    float fo = b->spec * schlick(b->f0, wo.z), fi = b->spec * schlick(b->f0, wi.z);
    float base = (1.0f - fo) * (1.0f - fi) * wi.z / SP_PI;
    float s = b->tint_strength;
    sp_v3 f = sp_v3_make(b->diffuse.x * base * tint_ch(s, b->tint.x, wi.z) * tint_ch(s, b->tint.x, wo.z),
                         b->diffuse.y * base * tint_ch(s, b->tint.y, wi.z) * tint_ch(s, b->tint.y, wo.z),
                         b->diffuse.z * base * tint_ch(s, b->tint.z, wi.z) * tint_ch(s, b->tint.z, wo.z));
    float pd = (1.0f - ps) * wi.z / SP_PI;
    if (ps > 0) {
        sp_v3 m = sp_v3_norm(sp_v3_add(wo, wi));
        float fr = b->spec * schlick(b->f0, sp_v3_dot(wo, m));
        float p1, p2 = 0, s2 = 0;
        float s1 = ggx_eval(b->alpha1, wo, wi, &p1);
        if (b->mix2 > 0) s2 = ggx_eval(b->alpha2, wo, wi, &p2);
        float spec = fr * ((1.0f - b->mix2) * s1 + b->mix2 * s2);
        f = sp_v3_add(f, sp_v3_make(spec, spec, spec));
        pd += ps * ((1.0f - b->mix2) * p1 + b->mix2 * p2);
    }
    *pdf = pd;
    return f;
}

static int layered_sample(const rt_bsdf *b, sp_v3 wo, const float u[4], sp_v3 *wi)
{
    if (wo.z <= 0) return 0;
    float ps = layered_pspec(b, wo.z);
    if (u[0] < ps) {
        float u0 = u[0] / ps; /* reuse for lobe choice */
        float alpha = (b->mix2 > 0 && u0 < b->mix2) ? b->alpha2 : b->alpha1;
        sp_v3 m = ggx_sample_vndf(alpha, wo, u[1], u[2]);
        float c = sp_v3_dot(wo, m);
        *wi = sp_v3_sub(sp_v3_scale(m, 2.0f * c), wo);
        return wi->z > 0;
    }
    float r = sqrtf(u[1]), phi = 2.0f * SP_PI * u[2];
    *wi = sp_v3_make(r * cosf(phi), r * sinf(phi), sqrtf(maxf(0.0f, 1.0f - u[1])));
    return wi->z > 0;
}

/* ---- hair ---- */

sp_v3 rt_hair_albedo(const rt_hair_params *hp)
{
    /* Inverse of Chiang's colour -> sigma_a mapping (eq. 9): c = exp(-sqrt(sigma_a) poly(beta_n)). */
    float bn = hp->beta_n, b2 = bn * bn, b3 = b2 * bn, b4 = b3 * bn, b5 = b4 * bn;
    float poly = 5.969f - 0.215f * bn + 2.532f * b2 - 10.73f * b3 + 5.574f * b4 + 0.245f * b5;
    return sp_v3_make(expf(-sqrtf(hp->sigma_a[0]) * poly), expf(-sqrtf(hp->sigma_a[1]) * poly),
                      expf(-sqrtf(hp->sigma_a[2]) * poly));
}

/* ---- dispatch ---- */

sp_v3 rt_bsdf_eval(const rt_bsdf *b, sp_v3 wo, sp_v3 wi, float *pdf)
{
    sp_v3 zero = sp_v3_make(0, 0, 0);
    *pdf = 0;
    switch (b->kind) {
    case RT_BSDF_LAYERED: {
        /* No light leaks through the geometric surface, whatever the shading normal says. */
        if (sp_v3_dot(wi, b->ng) <= 0 || sp_v3_dot(wo, b->ng) <= 0) return zero;
        return layered_eval(b, to_local(b, wo), to_local(b, wi), pdf);
    }
    case RT_BSDF_HAIR: {
        sp_v3 lo = to_local(b, wo), li = to_local(b, wi);
        float o[3] = {lo.x, lo.y, lo.z}, i[3] = {li.x, li.y, li.z}, f[3];
        if (b->hprep) {
            rt_hair_point_eval(b->hprep, &b->hpt, i, f, pdf);
        } else {
            rt_hair_eval(&b->hp, b->h, o, i, f);
            *pdf = rt_hair_pdf(&b->hp, b->h, o, i);
        }
        return sp_v3_make(f[0], f[1], f[2]);
    }
    case RT_BSDF_DIELECTRIC: return zero;
    }
    return zero;
}

int rt_bsdf_sample(const rt_bsdf *b, sp_v3 wo, const float u[4], sp_v3 *wi, sp_v3 *weight,
                   float *pdf, int *delta)
{
    *delta = 0;
    *pdf = 0;
    *weight = sp_v3_make(0, 0, 0);
    switch (b->kind) {
    case RT_BSDF_LAYERED: {
        sp_v3 lo = to_local(b, wo), li;
        if (!layered_sample(b, lo, u, &li)) return 0;
        *wi = to_world(b, li);
        sp_v3 f = rt_bsdf_eval(b, wo, *wi, pdf);
        if (!(*pdf > 0)) return 0;
        *weight = sp_v3_scale(f, 1.0f / *pdf);
        return 1;
    }
    case RT_BSDF_HAIR: {
        sp_v3 lo = to_local(b, wo);
        float o[3] = {lo.x, lo.y, lo.z}, i[3], w[3];
        if (b->hprep) rt_hair_point_sample(b->hprep, &b->hpt, u, i, w, pdf);
        else rt_hair_sample(&b->hp, b->h, o, u, i, w, pdf);
        if (!(*pdf > 0)) return 0;
        *wi = to_world(b, sp_v3_make(i[0], i[1], i[2]));
        *weight = sp_v3_make(w[0], w[1], w[2]);
        return 1;
    }
    case RT_BSDF_DIELECTRIC: {
        *delta = 1;
        *pdf = 1;
        /* n is the outward (front) normal; the incident side decides the relative index. */
        float c = sp_v3_dot(wo, b->n);
        sp_v3 n = c >= 0 ? b->n : sp_v3_scale(b->n, -1.0f);
        float ci = fabsf(c);
        /* n_t / n_i; a thin sheet has air on both sides */
        float eta = (c >= 0 || b->thin) ? b->eta : 1.0f / b->eta;
        float F = rt_fresnel_dielectric(ci, eta);
        sp_v3 refl = sp_v3_sub(sp_v3_scale(n, 2.0f * ci), wo);
        *weight = sp_v3_make(1, 1, 1);
        if (b->thin) {
            float R = F < 1.0f ? 2.0f * F / (1.0f + F) : 1.0f;
            *wi = u[0] < R ? refl : sp_v3_scale(wo, -1.0f);
            return 1;
        }
        if (u[0] < F) {
            *wi = refl;
            return 1;
        }
        float sin2_t = (1.0f - ci * ci) / (eta * eta);
        float ct = sqrtf(maxf(0.0f, 1.0f - sin2_t));
        /* wt = -wo/eta + (ci/eta - ct) n */
        *wi = sp_v3_norm(sp_v3_add(sp_v3_scale(wo, -1.0f / eta), sp_v3_scale(n, ci / eta - ct)));
        return 1;
    }
    }
    return 0;
}
