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
 * Everything is float; the Bessel function uses a 10-term series (exact to float below
 * x = 12) and its asymptotic log form above, and Mp is evaluated in log space when v <= 0.1,
 * where sinh(1/v) and I0 both overflow. */
#include "rt_hairbsdf.h"

#include <math.h>

#define HP_PI 3.14159265358979323846f
#define PMAX 3

typedef struct lobes {
    float sigma_a[3];
    float eta;
    float v[PMAX + 1];
    float s;
    float sin2k[3], cos2k[3];
} lobes;

static float sqr(float x) { return x * x; }
static float safe_sqrt(float x) { return x > 0.f ? sqrtf(x) : 0.f; }
static float safe_asin(float x) { return asinf(x < -1.f ? -1.f : (x > 1.f ? 1.f : x)); }

static void prepare(const rt_hair_params *p, lobes *l)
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
    l->s = 0.626657069f * (0.265f * bn + 1.194f * bn2 + 5.372f * bn22); /* sqrt(pi/8) */
    l->sin2k[0] = sinf(p->alpha * (HP_PI / 180.f));
    l->cos2k[0] = safe_sqrt(1.f - sqr(l->sin2k[0]));
    for (int i = 1; i < 3; i++) {
        l->sin2k[i] = 2.f * l->cos2k[i - 1] * l->sin2k[i - 1];
        l->cos2k[i] = sqr(l->cos2k[i - 1]) - sqr(l->sin2k[i - 1]);
    }
}

static float bessel_i0(float x)
{
    float val = 0.f, x2i = 1.f, ifact = 1.f, i4 = 1.f;
    for (int i = 0; i < 10; i++) {
        if (i > 1) ifact *= (float)i;
        val += x2i / (i4 * ifact * ifact);
        x2i *= x * x;
        i4 *= 4.f;
    }
    return val;
}

static float log_i0(float x)
{
    if (x > 12.f) return x + 0.5f * (-logf(2.f * HP_PI) + logf(1.f / x) + 1.f / (8.f * x));
    return logf(bessel_i0(x));
}

static float mp(float cos_i, float cos_o, float sin_i, float sin_o, float v)
{
    float a = cos_i * cos_o / v, b = sin_i * sin_o / v;
    if (v <= 0.1f) return expf(log_i0(a) - b - 1.f / v + 0.6931f + logf(1.f / (2.f * v)));
    return expf(-b) * bessel_i0(a) / (sinhf(1.f / v) * 2.f * v);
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

/* Attenuations ap[p][c] for the four lobes. */
static void attenuation(const lobes *l, float cos_o, float h, const float T[3], float ap[PMAX + 1][3])
{
    float cos_gamma_o = safe_sqrt(1.f - h * h);
    float f = fresnel_dielectric(cos_o * cos_gamma_o, l->eta);
    for (int c = 0; c < 3; c++) {
        ap[0][c] = f;
        ap[1][c] = sqr(1.f - f) * T[c];
        ap[2][c] = ap[1][c] * T[c] * f;
        float denom = 1.f - T[c] * f;
        ap[3][c] = denom > 1e-6f ? ap[2][c] * f * T[c] / denom : 0.f;
    }
}

static float phi_p(int p, float gamma_o, float gamma_t)
{
    return 2.f * (float)p * gamma_t - 2.f * gamma_o + (float)p * HP_PI;
}

static float logistic(float x, float s)
{
    x = fabsf(x);
    float e = expf(-x / s);
    return e / (s * sqr(1.f + e));
}

static float logistic_cdf(float x, float s) { return 1.f / (1.f + expf(-x / s)); }

static float np(float phi, int p, float s, float gamma_o, float gamma_t)
{
    float dphi = phi - phi_p(p, gamma_o, gamma_t);
    dphi = remainderf(dphi, 2.f * HP_PI); /* into [-pi, pi] */
    return logistic(dphi, s) / (logistic_cdf(HP_PI, s) - logistic_cdf(-HP_PI, s));
}

static float sample_trimmed_logistic(float u, float s)
{
    float ca = logistic_cdf(-HP_PI, s), k = logistic_cdf(HP_PI, s) - ca;
    float x = -s * logf(1.f / (u * k + ca) - 1.f);
    return x < -HP_PI ? -HP_PI : (x > HP_PI ? HP_PI : x);
}

/* theta_o rotated by the cuticle tilt for lobe p. */
static void tilt(const lobes *l, int p, float sin_o, float cos_o, float *sin_op, float *cos_op)
{
    if (p == 0) {
        *sin_op = sin_o * l->cos2k[1] - cos_o * l->sin2k[1];
        *cos_op = cos_o * l->cos2k[1] + sin_o * l->sin2k[1];
    } else if (p == 1) {
        *sin_op = sin_o * l->cos2k[0] + cos_o * l->sin2k[0];
        *cos_op = cos_o * l->cos2k[0] - sin_o * l->sin2k[0];
    } else if (p == 2) {
        *sin_op = sin_o * l->cos2k[2] + cos_o * l->sin2k[2];
        *cos_op = cos_o * l->cos2k[2] - sin_o * l->sin2k[2];
    } else {
        *sin_op = sin_o;
        *cos_op = cos_o;
    }
    *cos_op = fabsf(*cos_op);
}

/* Geometry shared by eval, pdf and sample for a given wo and h. */
typedef struct geom {
    float sin_o, cos_o, phi_o, gamma_o, gamma_t;
    float ap[PMAX + 1][3];
    float ap_pdf[PMAX + 1];
} geom;

static void setup(const lobes *l, float h, const float wo[3], geom *g)
{
    if (h < -1.f) h = -1.f;
    if (h > 1.f) h = 1.f;
    g->sin_o = wo[0] < -1.f ? -1.f : (wo[0] > 1.f ? 1.f : wo[0]);
    g->cos_o = safe_sqrt(1.f - sqr(g->sin_o));
    g->phi_o = atan2f(wo[2], wo[1]);
    g->gamma_o = safe_asin(h);
    float sin_t = g->sin_o / l->eta;
    float cos_t = safe_sqrt(1.f - sqr(sin_t));
    float cos_o = g->cos_o > 1e-6f ? g->cos_o : 1e-6f;
    float etap = sqrtf(l->eta * l->eta - sqr(g->sin_o)) / cos_o;
    float sin_gt = h / etap;
    float cos_gt = safe_sqrt(1.f - sqr(sin_gt));
    g->gamma_t = safe_asin(sin_gt);
    float T[3];
    for (int c = 0; c < 3; c++) T[c] = expf(-l->sigma_a[c] * (2.f * cos_gt / cos_t));
    attenuation(l, g->cos_o, h, T, g->ap);
    float sum = 0.f;
    for (int p = 0; p <= PMAX; p++) {
        g->ap_pdf[p] = 0.2126f * g->ap[p][0] + 0.7152f * g->ap[p][1] + 0.0722f * g->ap[p][2];
        sum += g->ap_pdf[p];
    }
    for (int p = 0; p <= PMAX; p++) g->ap_pdf[p] = sum > 0.f ? g->ap_pdf[p] / sum : (p == 0 ? 1.f : 0.f);
}

static void eval_g(const lobes *l, const geom *g, const float wi[3], float f[3])
{
    float sin_i = wi[0] < -1.f ? -1.f : (wi[0] > 1.f ? 1.f : wi[0]);
    float cos_i = safe_sqrt(1.f - sqr(sin_i));
    float phi = atan2f(wi[2], wi[1]) - g->phi_o;
    f[0] = f[1] = f[2] = 0.f;
    for (int p = 0; p < PMAX; p++) {
        float so, co;
        tilt(l, p, g->sin_o, g->cos_o, &so, &co);
        float w = mp(cos_i, co, sin_i, so, l->v[p]) * np(phi, p, l->s, g->gamma_o, g->gamma_t);
        for (int c = 0; c < 3; c++) f[c] += w * g->ap[p][c];
    }
    float w = mp(cos_i, g->cos_o, sin_i, g->sin_o, l->v[PMAX]) / (2.f * HP_PI);
    for (int c = 0; c < 3; c++) f[c] += w * g->ap[PMAX][c];
}

static float pdf_g(const lobes *l, const geom *g, const float wi[3])
{
    float sin_i = wi[0] < -1.f ? -1.f : (wi[0] > 1.f ? 1.f : wi[0]);
    float cos_i = safe_sqrt(1.f - sqr(sin_i));
    float phi = atan2f(wi[2], wi[1]) - g->phi_o;
    float pdf = 0.f;
    for (int p = 0; p < PMAX; p++) {
        if (g->ap_pdf[p] <= 0.f) continue;
        float so, co;
        tilt(l, p, g->sin_o, g->cos_o, &so, &co);
        pdf += mp(cos_i, co, sin_i, so, l->v[p]) * g->ap_pdf[p] * np(phi, p, l->s, g->gamma_o, g->gamma_t);
    }
    pdf += mp(cos_i, g->cos_o, sin_i, g->sin_o, l->v[PMAX]) * g->ap_pdf[PMAX] / (2.f * HP_PI);
    return pdf;
}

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
    lobes l;
    geom g;
    prepare(hp, &l);
    setup(&l, h, wo, &g);
    eval_g(&l, &g, wi, f_out);
}

float rt_hair_pdf(const rt_hair_params *hp, float h, const float wo[3], const float wi[3])
{
    lobes l;
    geom g;
    prepare(hp, &l);
    setup(&l, h, wo, &g);
    return pdf_g(&l, &g, wi);
}

void rt_hair_sample(const rt_hair_params *hp, float h, const float wo[3], const float u[4], float wi[3],
                    float weight[3], float *pdf)
{
    lobes l;
    geom g;
    prepare(hp, &l);
    setup(&l, h, wo, &g);
    float u0 = u[0];
    int p;
    for (p = 0; p < PMAX; p++) {
        if (u0 < g.ap_pdf[p]) break;
        u0 -= g.ap_pdf[p];
    }
    float so, co;
    tilt(&l, p, g.sin_o, g.cos_o, &so, &co);
    float u1 = u[1] > 1e-5f ? u[1] : 1e-5f;
    float v = l.v[p];
    float cos_t = 1.f + v * logf(u1 + (1.f - u1) * expf(-2.f / v));
    float sin_t = safe_sqrt(1.f - sqr(cos_t));
    float cos_phi = cosf(2.f * HP_PI * u[2]);
    float sin_i = -cos_t * so + sin_t * cos_phi * co;
    if (sin_i > 1.f) sin_i = 1.f;
    if (sin_i < -1.f) sin_i = -1.f;
    float cos_i = safe_sqrt(1.f - sqr(sin_i));
    float dphi;
    if (p < PMAX) dphi = phi_p(p, g.gamma_o, g.gamma_t) + sample_trimmed_logistic(u[3], l.s);
    else dphi = 2.f * HP_PI * u[3];
    float phi_i = g.phi_o + dphi;
    wi[0] = sin_i;
    wi[1] = cos_i * cosf(phi_i);
    wi[2] = cos_i * sinf(phi_i);
    *pdf = pdf_g(&l, &g, wi);
    float f[3];
    eval_g(&l, &g, wi, f);
    for (int c = 0; c < 3; c++) weight[c] = *pdf > 0.f ? f[c] / *pdf : 0.f;
    if (!(*pdf > 0.f)) *pdf = 0.f;
}

float rt_hair_h_from_normal(const float wo[3], const float n[3])
{
    /* Azimuths in the y-z plane: h = sin(phi_o - phi_n) = sin phi_o cos phi_n - cos phi_o sin phi_n. */
    float lo = sqrtf(wo[1] * wo[1] + wo[2] * wo[2]), ln = sqrtf(n[1] * n[1] + n[2] * n[2]);
    if (lo <= 0.f || ln <= 0.f) return 0.f;
    float h = (wo[2] * n[1] - wo[1] * n[2]) / (lo * ln);
    return h < -1.f ? -1.f : (h > 1.f ? 1.f : h);
}
