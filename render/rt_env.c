/* rt_env: lat-long environment light with importance sampling.
 *
 * The map is treated as piecewise constant over its texels (lookup = nearest texel), which
 * makes the sampling pdf exact: a texel is chosen with probability proportional to its
 * luminance times sin(theta) of its row centre (the solid angle it covers), via a marginal
 * CDF over rows and a conditional CDF per row, and a point is then drawn uniformly in (s, t)
 * inside it. The solid-angle pdf is p_texel * w * h / (2 pi^2 sin theta). Texels of zero
 * luminance get a tiny floor so that every direction stays sampleable (MIS then needs no
 * special case for black regions). The tables are built once per map and reused for every
 * render; rotation and exposure are applied per render, outside. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rt_internal.h"

static float lum(const float *c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

sp_v3 rt_env_dir(float s, float t)
{
    float phi = 2.0f * SP_PI * (s - 0.5f), theta = SP_PI * t;
    float st = sinf(theta);
    return sp_v3_make(sinf(phi) * st, cosf(theta), -cosf(phi) * st);
}

void rt_env_st(sp_v3 d, float *s, float *t)
{
    float y = d.y < -1.0f ? -1.0f : (d.y > 1.0f ? 1.0f : d.y);
    *t = acosf(y) / SP_PI;
    *s = atan2f(d.x, -d.z) / (2.0f * SP_PI) + 0.5f;
}

static void texel_of(const rt_env *e, sp_v3 d, int *x, int *y)
{
    float s, t;
    rt_env_st(d, &s, &t);
    int xi = (int)(s * (float)e->w), yi = (int)(t * (float)e->h);
    *x = xi < 0 ? 0 : (xi >= e->w ? e->w - 1 : xi);
    *y = yi < 0 ? 0 : (yi >= e->h ? e->h - 1 : yi);
}

rt_env *rt_env_new_constant(float r, float g, float b)
{
    rt_env *e = calloc(1, sizeof *e);
    if (!e) return NULL;
    e->rgb = malloc(3 * sizeof(float));
    if (!e->rgb) { free(e); return NULL; }
    e->rgb[0] = r; e->rgb[1] = g; e->rgb[2] = b;
    e->w = e->h = 1;
    e->constant = 1;
    return e;
}

rt_env *rt_env_new_image(const float *rgb, int w, int h, sp_err *err)
{
    if (!rgb || w < 1 || h < 1) {
        sp_err_set(err, "rt_env_new_image: need a non-empty image (got %dx%d)", w, h);
        return NULL;
    }
    rt_env *e = calloc(1, sizeof *e);
    size_t n = (size_t)w * (size_t)h;
    if (e) {
        e->rgb = malloc(3 * n * sizeof(float));
        e->marg_cdf = malloc(((size_t)h + 1) * sizeof(float));
        e->cond_cdf = malloc((size_t)h * ((size_t)w + 1) * sizeof(float));
        e->texel_pdf = malloc(n * sizeof(float));
    }
    if (!e || !e->rgb || !e->marg_cdf || !e->cond_cdf || !e->texel_pdf) {
        rt_env_free(e);
        sp_err_set(err, "rt_env_new_image: out of memory (%dx%d)", w, h);
        return NULL;
    }
    e->w = w;
    e->h = h;
    double maxw = 0;
    for (size_t i = 0; i < 3 * n; i++) {
        float v = rgb[i];
        e->rgb[i] = (v > 0.0f && v < 1e30f) ? v : 0.0f; /* NaN, inf and negatives out */
    }
    for (size_t i = 0; i < n; i++) {
        double l = lum(e->rgb + 3 * i);
        if (l > maxw) maxw = l;
    }
    double floor_w = maxw > 0 ? maxw * 1e-6 : 1.0;
    /* Row sums in double, so CDFs of big maps stay monotone and exact enough. */
    double *roww = malloc((size_t)h * sizeof(double));
    if (!roww) {
        rt_env_free(e);
        sp_err_set(err, "rt_env_new_image: out of memory");
        return NULL;
    }
    double total = 0;
    for (int y = 0; y < h; y++) {
        double st = sin(3.14159265358979323846 * (y + 0.5) / h);
        float *cdf = e->cond_cdf + (size_t)y * (w + 1);
        double acc = 0;
        cdf[0] = 0;
        for (int x = 0; x < w; x++) {
            double wt = (lum(e->rgb + 3 * ((size_t)y * w + x)) + floor_w) * st;
            e->texel_pdf[(size_t)y * w + x] = (float)wt;
            acc += wt;
            cdf[x + 1] = (float)acc;
        }
        for (int x = 1; x <= w; x++) cdf[x] = (float)(cdf[x] / acc);
        cdf[w] = 1.0f;
        roww[y] = acc;
        total += acc;
    }
    e->marg_cdf[0] = 0;
    double acc = 0;
    for (int y = 0; y < h; y++) {
        acc += roww[y];
        e->marg_cdf[y + 1] = (float)(acc / total);
    }
    e->marg_cdf[h] = 1.0f;
    for (size_t i = 0; i < n; i++) e->texel_pdf[i] = (float)(e->texel_pdf[i] / total);
    e->total = (float)total;
    free(roww);
    return e;
}

void rt_env_free(rt_env *e)
{
    if (!e) return;
    free(e->rgb);
    free(e->marg_cdf);
    free(e->cond_cdf);
    free(e->texel_pdf);
    free(e);
}

sp_v3 rt_env_lookup(const rt_env *e, sp_v3 d)
{
    if (e->constant) return sp_v3_make(e->rgb[0], e->rgb[1], e->rgb[2]);
    int x, y;
    texel_of(e, d, &x, &y);
    const float *c = e->rgb + 3 * ((size_t)y * e->w + x);
    return sp_v3_make(c[0], c[1], c[2]);
}

/* Largest i in [0, n) with cdf[i] <= u (cdf has n+1 entries, cdf[0] = 0, cdf[n] = 1). */
static int cdf_find(const float *cdf, int n, float u)
{
    int lo = 0, hi = n;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (cdf[mid] <= u) lo = mid;
        else hi = mid;
    }
    return lo;
}

sp_v3 rt_env_sample(const rt_env *e, float u1, float u2, sp_v3 *dir, float *pdf)
{
    if (e->constant) {
        /* uniform sphere */
        float z = 1.0f - 2.0f * u1, r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * SP_PI * u2;
        *dir = sp_v3_make(r * cosf(phi), z, r * sinf(phi));
        *pdf = 1.0f / (4.0f * SP_PI);
        return sp_v3_make(e->rgb[0], e->rgb[1], e->rgb[2]);
    }
    int y = cdf_find(e->marg_cdf, e->h, u1);
    float m0 = e->marg_cdf[y], m1 = e->marg_cdf[y + 1];
    float fy = m1 > m0 ? (u1 - m0) / (m1 - m0) : 0.5f;
    const float *cdf = e->cond_cdf + (size_t)y * (e->w + 1);
    int x = cdf_find(cdf, e->w, u2);
    float c0 = cdf[x], c1 = cdf[x + 1];
    float fx = c1 > c0 ? (u2 - c0) / (c1 - c0) : 0.5f;
    fx = fminf(fmaxf(fx, 0.0f), 0.99999f);
    fy = fminf(fmaxf(fy, 0.0f), 0.99999f);
    float s = ((float)x + fx) / (float)e->w, t = ((float)y + fy) / (float)e->h;
    *dir = rt_env_dir(s, t);
    /* Uniform inside the texel in (s,t): pdf_st = p_texel * w * h, and dOmega =
     * 2 pi^2 sin(theta) ds dt with the exact sin(theta) of the point (the row-centre sin in the
     * weights only shapes the distribution; the pdf stays exact). */
    float sth = sinf(SP_PI * t);
    *pdf = sth > 1e-7f ? e->texel_pdf[(size_t)y * e->w + x] * (float)e->w * (float)e->h /
                             (2.0f * SP_PI * SP_PI * sth)
                       : 0.0f;
    const float *c = e->rgb + 3 * ((size_t)y * e->w + x);
    return sp_v3_make(c[0], c[1], c[2]);
}

float rt_env_pdf(const rt_env *e, sp_v3 d)
{
    if (e->constant) return 1.0f / (4.0f * SP_PI);
    int x, y;
    texel_of(e, d, &x, &y);
    float sth = sqrtf(fmaxf(0.0f, 1.0f - d.y * d.y));
    if (sth < 1e-7f) return 0.0f;
    return e->texel_pdf[(size_t)y * e->w + x] * (float)e->w * (float)e->h /
           (2.0f * SP_PI * SP_PI * sth);
}
