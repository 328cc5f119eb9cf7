/* rt_hairbsdf: Chiang et al. 2016 hair BSDF (see the header for the frame and conventions).
 *
 * The structure follows the paper and its well-tested pbrt-v3 realisation: the roughness
 * mappings beta_m -> longitudinal variance v and beta_n -> logistic scale s are Chiang's fits;
 * the TT lobe gets v/4 and TRT and the residual 4v; the cuticle tilt rotates theta_o by
 * -2 alpha (R), +alpha (TT), +4 alpha (TRT). The sampling picks a lobe in proportion to the
 * luminance of its attenuation Ap, samples the longitudinal angle exactly (d'Eon's spherical
 * Gaussian construction, whose marginal in theta is Mp) and the azimuth exactly from the
 * trimmed logistic, so the pdf is the same mixture evaluated in closed form and the weight is
 * close to the attenuation (no fireflies from poor sampling).
 *
 * Cost (issue 10): the evaluation runs three times per hair vertex of a path (light sample,
 * BSDF sample, its pdf) and was a third of a hair sample's time, mostly in libm. So:
 * - Everything that depends on the material alone (variances, logistic scale and the trimmed
 *   logistic's normalisation, cuticle tilt sin/cos, the Mp normalisations 1/(v (1 - e^{-2/v})),
 *   e^{-2/v} for sampling) is an rt_hair_prep, made once per material (rt_scene caches it).
 * - Everything that depends on (h, wo) alone (gamma_o, gamma_t, attenuations, lobe pdfs, tilted
 *   theta_o per lobe) is an rt_hair_point, made once per shading point; eval and pdf are one
 *   pass that shares Mp Np between them.
 * - Mp = e^{-b} I0(a) / (2 v sinh(1/v)) is written as K_v P(a) e^{-b-1/v} (a <= 3.75) or
 *   K_v Q(3.75/a) a^{-1/2} e^{a-b-1/v} (a > 3.75) with Abramowitz & Stegun 9.8.1 / 9.8.2 for
 *   P and Q (I0 to a relative 5e-7); the exponent is <= 0 always, so no log form is needed and
 *   nothing overflows at low roughness.
 * - exp, log, sin/cos, atan2 and asin are inline polynomial approximations (below) with stated
 *   relative/absolute errors of ~1e-6 or better; tests/render/test_hair_approx.c checks Mp, Np
 *   and the whole f against double-precision exact formulas over a grid of angles and
 *   roughnesses (Mp within 1e-3 and Np within 1e-4 relative, both dominated by float rounding
 *   of the exponent at the lowest roughness; f within 2e-4 of its largest channel). */
#include "rt_hairbsdf.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define HP_PI 3.14159265358979323846f
#define PMAX 3

static inline float sqr(float x) { return x * x; }
static inline float safe_sqrt(float x) { return x > 0.f ? sqrtf(x) : 0.f; }
static inline float clamp1(float x) { return x < -1.f ? -1.f : (x > 1.f ? 1.f : x); }

/* ---- fast math ---------------------------------------------------------------------------- */

static inline float bits_f(uint32_t u) { float f; memcpy(&f, &u, 4); return f; }
static inline uint32_t f_bits(float f) { uint32_t u; memcpy(&u, &f, 4); return u; }
static inline int round_i(float x) { return (int)(x < 0.f ? x - 0.5f : x + 0.5f); }

/* e^x: x = n ln2 + r, |r| <= ln2/2, degree-7 Taylor of e^r (truncation < 3e-9 relative);
 * results below 2^-126 are 0 (the renderer flushes denormals anyway). */
static inline float fexp(float x)
{
    if (x < -87.3f) return 0.f;
    if (x > 88.f) x = 88.f;
    int n = round_i(x * 1.44269504f);
    float r = x - (float)n * 0.693145752f - (float)n * 1.42860677e-6f; /* Cody-Waite ln2 split */
    float p = 1.f + r * (1.f + r * (0.5f + r * (1.f / 6.f + r * (1.f / 24.f + r * (1.f / 120.f + r * (1.f / 720.f + r * (1.f / 5040.f)))))));
    return p * bits_f((uint32_t)(n + 127) << 23);
}

/* log x for x > 0 (normal floats): x = m 2^e with m in [sqrt(1/2), sqrt(2)), log m = 2 atanh z,
 * z = (m-1)/(m+1), |z| <= 0.172, odd series to z^11 (truncation < 1e-10). */
static inline float flog(float x)
{
    uint32_t u = f_bits(x);
    int e = (int)((u >> 23) & 0xff) - 127;
    float m = bits_f((u & 0x007fffffu) | 0x3f800000u);
    if (m > 1.41421356f) { m *= 0.5f; e++; }
    float z = (m - 1.f) / (m + 1.f), z2 = z * z;
    float s = z * (2.f + z2 * (2.f / 3.f + z2 * (2.f / 5.f + z2 * (2.f / 7.f + z2 * (2.f / 9.f + z2 * (2.f / 11.f))))));
    return s + (float)e * 0.693147181f;
}

/* sin and cos: quadrant reduction by pi/2 (two-part constant), Taylor to degree 11 / 12 on
 * |r| <= pi/4 (truncation < 1e-10). Arguments up to a few hundred radians. */
static inline void fsincos(float x, float *s, float *c)
{
    int k = round_i(x * 0.636619772f);
    float r = x - (float)k * 1.57079637f + (float)k * 4.37113883e-8f;
    float r2 = r * r;
    float sr = r * (1.f + r2 * (-1.f / 6.f + r2 * (1.f / 120.f + r2 * (-1.f / 5040.f + r2 * (1.f / 362880.f + r2 * (-1.f / 39916800.f))))));
    float cr = 1.f + r2 * (-0.5f + r2 * (1.f / 24.f + r2 * (-1.f / 720.f + r2 * (1.f / 40320.f + r2 * (-1.f / 3628800.f + r2 * (1.f / 479001600.f))))));
    switch (k & 3) {
    case 0: *s = sr; *c = cr; break;
    case 1: *s = cr; *c = -sr; break;
    case 2: *s = -sr; *c = -cr; break;
    default: *s = -cr; *c = sr; break;
    }
}

/* atan of a in [0, 1]: above tan(pi/8) via pi/4 + atan((a-1)/(a+1)), then the odd Taylor
 * series to z^17 on |z| <= 0.4143 (truncation < 2e-8 rad). */
static inline float fatan01(float a)
{
    float off = 0.f;
    if (a > 0.414213562f) { a = (a - 1.f) / (a + 1.f); off = 0.785398163f; }
    float z2 = a * a;
    float p = a * (1.f + z2 * (-1.f / 3.f + z2 * (1.f / 5.f + z2 * (-1.f / 7.f + z2 * (1.f / 9.f + z2 * (-1.f / 11.f + z2 * (1.f / 13.f + z2 * (-1.f / 15.f + z2 * (1.f / 17.f)))))))));
    return off + p;
}

static inline float fatan2(float y, float x)
{
    float ax = fabsf(x), ay = fabsf(y);
    float mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
    if (!(mx > 0.f)) return 0.f;
    float r = fatan01(mn / mx);
    if (ay > ax) r = 1.57079633f - r;
    if (x < 0.f) r = HP_PI - r;
    return y < 0.f ? -r : r;
}

static inline float fasin(float x)
{
    x = clamp1(x);
    return fatan2(x, safe_sqrt(1.f - x * x));
}

float rt_hair_fexp(float x) { return fexp(x); }
float rt_hair_flog(float x) { return flog(x); }
float rt_hair_fatan2(float y, float x) { return fatan2(y, x); }
void rt_hair_fsincos(float x, float *s, float *c) { fsincos(x, s, c); }

/* ---- the model's pieces ------------------------------------------------------------------- */

/* Mp with K = 1 / (v (1 - e^{-2/v})) given (A&S 9.8.1 / 9.8.2 for I0). */
static inline float mp_k(float cos_i, float cos_o, float sin_i, float sin_o, float v, float inv_v, float k)
{
    float a = cos_i * cos_o * inv_v, b = sin_i * sin_o * inv_v;
    if (a <= 3.75f) {
        float t = sqr(a * (1.f / 3.75f));
        float i0 = 1.f + t * (3.5156229f + t * (3.0899424f + t * (1.2067492f + t * (0.2659732f + t * (0.0360768f + t * 0.0045813f)))));
        return k * i0 * fexp(-b - inv_v);
    }
    float t = 3.75f / a;
    float q = 0.39894228f + t * (0.01328592f + t * (0.00225319f + t * (-0.00157565f + t * (0.00916281f + t * (-0.02057706f + t * (0.02635537f + t * (-0.01647633f + t * 0.00392377f)))))));
    (void)v;
    return k * q / sqrtf(a) * fexp((cos_i * cos_o - 1.f) * inv_v - b);
}

static float mp_norm(float v) { return 1.f / (v * -expm1f(-2.f / v)); }

float rt_hair_mp(float cos_i, float cos_o, float sin_i, float sin_o, float v)
{
    return mp_k(cos_i, cos_o, sin_i, sin_o, v, 1.f / v, mp_norm(v));
}

static float logistic_cdf(float x, float s) { return 1.f / (1.f + expf(-x / s)); }

/* Trimmed logistic on [-pi, pi] at dphi (any real; wrapped): e/(1+e)^2 norm, e = e^{-|x|/s}. */
static inline float np_k(float dphi, float inv_s, float norm)
{
    int k = round_i(dphi * (0.5f / HP_PI));
    dphi -= (float)k * (2.f * HP_PI);
    float e = fexp(-fabsf(dphi) * inv_s);
    return e / sqr(1.f + e) * norm;
}

static float np_norm(float s) { return 1.f / (s * (logistic_cdf(HP_PI, s) - logistic_cdf(-HP_PI, s))); }

float rt_hair_np(float dphi, float s) { return np_k(dphi, 1.f / s, np_norm(s)); }

void rt_hair_prepare(const rt_hair_params *p, rt_hair_prep *l)
{
    float bm = p->beta_m < 1e-3f ? 1e-3f : p->beta_m;
    float bn = p->beta_n < 1e-3f ? 1e-3f : p->beta_n;
    float bm2 = bm * bm, bm4 = bm2 * bm2, bm8 = bm4 * bm4, bm16 = bm8 * bm8;
    float bm20 = bm16 * bm4;
    float bn2 = bn * bn, bn4 = bn2 * bn2, bn8 = bn4 * bn4, bn16 = bn8 * bn8;
    float bn22 = bn16 * bn4 * bn2;
    for (int c = 0; c < 3; c++) l->sigma_a[c] = p->sigma_a[c] > 0.f ? p->sigma_a[c] : 0.f;
    l->eta = p->eta > 1.0001f ? p->eta : 1.0001f;
    l->v[0] = sqr(0.726f * bm + 0.812f * bm2 + 3.7f * bm20);
    l->v[1] = 0.25f * l->v[0];
    l->v[2] = 4.f * l->v[0];
    l->v[3] = l->v[2];
    for (int i = 0; i <= PMAX; i++) {
        l->inv_v[i] = 1.f / l->v[i];
        l->mp_k[i] = mp_norm(l->v[i]);
        l->e2v[i] = expf(-2.f / l->v[i]);
    }
    l->s = 0.626657069f * (0.265f * bn + 1.194f * bn2 + 5.372f * bn22); /* sqrt(pi/8) */
    l->inv_s = 1.f / l->s;
    l->np_k = np_norm(l->s);
    l->cdf_lo = logistic_cdf(-HP_PI, l->s);
    l->cdf_k = logistic_cdf(HP_PI, l->s) - l->cdf_lo;
    l->sin2k[0] = sinf(p->alpha * (HP_PI / 180.f));
    l->cos2k[0] = safe_sqrt(1.f - sqr(l->sin2k[0]));
    for (int i = 1; i < 3; i++) {
        l->sin2k[i] = 2.f * l->cos2k[i - 1] * l->sin2k[i - 1];
        l->cos2k[i] = sqr(l->cos2k[i - 1]) - sqr(l->sin2k[i - 1]);
    }
}

static float fresnel_dielectric(float cos_i, float eta)
{
    if (cos_i < 0.f) cos_i = -cos_i;
    if (cos_i > 1.f) cos_i = 1.f;
    float sin_i = safe_sqrt(1.f - cos_i * cos_i);
    float sin_t = sin_i / eta;
    if (sin_t >= 1.f) return 1.f;
    float cos_t = safe_sqrt(1.f - sin_t * sin_t);
    float rpar = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    float rper = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5f * (rpar * rpar + rper * rper);
}

void rt_hair_point_setup(const rt_hair_prep *l, float h, const float wo[3], rt_hair_point *g)
{
    h = clamp1(h);
    g->sin_o = clamp1(wo[0]);
    g->cos_o = safe_sqrt(1.f - sqr(g->sin_o));
    g->phi_o = fatan2(wo[2], wo[1]);
    float gamma_o = fasin(h);
    float sin_t = g->sin_o / l->eta;
    float cos_t = safe_sqrt(1.f - sqr(sin_t));
    float cos_o = g->cos_o > 1e-6f ? g->cos_o : 1e-6f;
    float etap = sqrtf(l->eta * l->eta - sqr(g->sin_o)) / cos_o;
    float sin_gt = h / etap;
    float cos_gt = safe_sqrt(1.f - sqr(sin_gt));
    float gamma_t = fasin(sin_gt);
    for (int p = 0; p < PMAX; p++) g->phi_p[p] = 2.f * (float)p * gamma_t - 2.f * gamma_o + (float)p * HP_PI;
    float T[3];
    for (int c = 0; c < 3; c++) T[c] = fexp(-l->sigma_a[c] * (2.f * cos_gt / cos_t));
    float f = fresnel_dielectric(g->cos_o * safe_sqrt(1.f - h * h), l->eta);
    for (int c = 0; c < 3; c++) {
        g->ap[0][c] = f;
        g->ap[1][c] = sqr(1.f - f) * T[c];
        g->ap[2][c] = g->ap[1][c] * T[c] * f;
        float denom = 1.f - T[c] * f;
        g->ap[3][c] = denom > 1e-6f ? g->ap[2][c] * f * T[c] / denom : 0.f;
    }
    float sum = 0.f;
    for (int p = 0; p <= PMAX; p++) {
        g->ap_pdf[p] = 0.2126f * g->ap[p][0] + 0.7152f * g->ap[p][1] + 0.0722f * g->ap[p][2];
        sum += g->ap_pdf[p];
    }
    for (int p = 0; p <= PMAX; p++) g->ap_pdf[p] = sum > 0.f ? g->ap_pdf[p] / sum : (p == 0 ? 1.f : 0.f);
    /* theta_o rotated by the cuticle tilt per lobe: -2 alpha (R), +alpha (TT), +4 alpha (TRT) */
    const float so = g->sin_o, co = g->cos_o;
    g->sin_op[0] = so * l->cos2k[1] - co * l->sin2k[1];
    g->cos_op[0] = fabsf(co * l->cos2k[1] + so * l->sin2k[1]);
    g->sin_op[1] = so * l->cos2k[0] + co * l->sin2k[0];
    g->cos_op[1] = fabsf(co * l->cos2k[0] - so * l->sin2k[0]);
    g->sin_op[2] = so * l->cos2k[2] + co * l->sin2k[2];
    g->cos_op[2] = fabsf(co * l->cos2k[2] - so * l->sin2k[2]);
    g->sin_op[3] = so;
    g->cos_op[3] = co;
}

void rt_hair_point_eval(const rt_hair_prep *l, const rt_hair_point *g, const float wi[3], float f[3], float *pdf)
{
    float sin_i = clamp1(wi[0]);
    float cos_i = safe_sqrt(1.f - sqr(sin_i));
    float phi = fatan2(wi[2], wi[1]) - g->phi_o;
    float fr = 0.f, fg = 0.f, fb = 0.f, pd = 0.f;
    for (int p = 0; p <= PMAX; p++) {
        float w = mp_k(cos_i, g->cos_op[p], sin_i, g->sin_op[p], l->v[p], l->inv_v[p], l->mp_k[p]);
        w *= p < PMAX ? np_k(phi - g->phi_p[p], l->inv_s, l->np_k) : 1.f / (2.f * HP_PI);
        fr += w * g->ap[p][0];
        fg += w * g->ap[p][1];
        fb += w * g->ap[p][2];
        pd += w * g->ap_pdf[p];
    }
    f[0] = fr;
    f[1] = fg;
    f[2] = fb;
    if (pdf) *pdf = pd;
}

void rt_hair_point_sample(const rt_hair_prep *l, const rt_hair_point *g, const float u[4], float wi[3],
                          float weight[3], float *pdf)
{
    float u0 = u[0];
    int p;
    for (p = 0; p < PMAX; p++) {
        if (u0 < g->ap_pdf[p]) break;
        u0 -= g->ap_pdf[p];
    }
    float so = g->sin_op[p], co = g->cos_op[p];
    float u1 = u[1] > 1e-5f ? u[1] : 1e-5f;
    float v = l->v[p];
    float cos_t = 1.f + v * flog(u1 + (1.f - u1) * l->e2v[p]);
    float sin_t = safe_sqrt(1.f - sqr(cos_t));
    float s2, cos_phi;
    fsincos(2.f * HP_PI * u[2], &s2, &cos_phi);
    float sin_i = clamp1(-cos_t * so + sin_t * cos_phi * co);
    float cos_i = safe_sqrt(1.f - sqr(sin_i));
    float dphi;
    if (p < PMAX) {
        float x = -l->s * flog(1.f / (u[3] * l->cdf_k + l->cdf_lo) - 1.f);
        dphi = g->phi_p[p] + (x < -HP_PI ? -HP_PI : (x > HP_PI ? HP_PI : x));
    } else {
        dphi = 2.f * HP_PI * u[3];
    }
    float sp, cp;
    fsincos(g->phi_o + dphi, &sp, &cp);
    wi[0] = sin_i;
    wi[1] = cos_i * cp;
    wi[2] = cos_i * sp;
    float f[3];
    rt_hair_point_eval(l, g, wi, f, pdf);
    for (int c = 0; c < 3; c++) weight[c] = *pdf > 0.f ? f[c] / *pdf : 0.f;
    if (!(*pdf > 0.f)) *pdf = 0.f;
}

/* ---- parameters and the one-shot entry points ---------------------------------------------- */

void rt_hair_params_from_melanin(float eumelanin, float pheomelanin, rt_hair_params *out)
{
    static const float eu[3] = {0.419f, 0.697f, 1.37f};
    static const float ph[3] = {0.187f, 0.4f, 1.05f};
    if (eumelanin < 0.f) eumelanin = 0.f;
    if (pheomelanin < 0.f) pheomelanin = 0.f;
    for (int c = 0; c < 3; c++) out->sigma_a[c] = eumelanin * eu[c] + pheomelanin * ph[c];
    out->beta_m = 0.3f;
    out->beta_n = 0.3f;
    out->alpha = 2.f;
    out->eta = 1.55f;
}

void rt_hair_sigma_a_from_color(const float color[3], float beta_n, float sigma_a[3])
{
    float b = beta_n, b2 = b * b, b3 = b2 * b, b4 = b3 * b, b5 = b4 * b;
    float d = 5.969f - 0.215f * b + 2.532f * b2 - 10.73f * b3 + 5.574f * b4 + 0.245f * b5;
    for (int c = 0; c < 3; c++) {
        float x = color[c] < 1e-4f ? 1e-4f : (color[c] > 1.f ? 1.f : color[c]);
        sigma_a[c] = sqr(logf(x) / d);
    }
}

void rt_hair_eval(const rt_hair_params *hp, float h, const float wo[3], const float wi[3], float f_out[3])
{
    rt_hair_prep l;
    rt_hair_point g;
    rt_hair_prepare(hp, &l);
    rt_hair_point_setup(&l, h, wo, &g);
    rt_hair_point_eval(&l, &g, wi, f_out, NULL);
}

float rt_hair_pdf(const rt_hair_params *hp, float h, const float wo[3], const float wi[3])
{
    rt_hair_prep l;
    rt_hair_point g;
    float f[3], pdf;
    rt_hair_prepare(hp, &l);
    rt_hair_point_setup(&l, h, wo, &g);
    rt_hair_point_eval(&l, &g, wi, f, &pdf);
    return pdf;
}

void rt_hair_sample(const rt_hair_params *hp, float h, const float wo[3], const float u[4], float wi[3],
                    float weight[3], float *pdf)
{
    rt_hair_prep l;
    rt_hair_point g;
    rt_hair_prepare(hp, &l);
    rt_hair_point_setup(&l, h, wo, &g);
    rt_hair_point_sample(&l, &g, u, wi, weight, pdf);
}

float rt_hair_h_from_normal(const float wo[3], const float n[3])
{
    /* Azimuths in the y-z plane: h = sin(phi_o - phi_n) = sin phi_o cos phi_n - cos phi_o sin phi_n. */
    float lo = sqrtf(wo[1] * wo[1] + wo[2] * wo[2]), ln = sqrtf(n[1] * n[1] + n[2] * n[2]);
    if (lo <= 0.f || ln <= 0.f) return 0.f;
    float h = (wo[2] * n[1] - wo[1] * n[2]) / (lo * ln);
    return h < -1.f ? -1.f : (h > 1.f ? 1.f : h);
}
