/* rt_denoise: the a-trous wavelet filter with variance-guided edge stopping.
 *
 * The path tracer's noise sits mostly in the lighting, not in the texture: dividing rgb by
 * the albedo AOV (demodulation) leaves a smooth irradiance-like signal whose freckles, pores
 * and strand colours do not count as edges; it is filtered and multiplied back by the same
 * albedo, so a pixel the filter leaves alone comes back unchanged.
 *
 * Each pass i blurs with the 5 x 5 B3-spline kernel (1/16, 1/4, 3/8, 1/4, 1/16) whose taps are
 * 2^i pixels apart (Dammertz et al. 2010), so five passes reach 61 pixels for 125 taps per
 * pixel. A tap q of pixel p is weighted by
 *   h(q) [label_p == label_q] max(0, n_p.n_q)^P exp(-|z_p - z_q| / (s_z z_p d)
 *         - |l_p - l_q| / (s_l sigma_p) - |a_p - a_q|_1 / s_a)
 * with d the tap distance in pixels, l the demodulated luminance and sigma_p the standard
 * deviation of p's estimate, from the renderer's per-pixel variance of the mean (prefiltered
 * 3 x 3 as in SVGF) and carried through the passes as var' = sum w^2 var / (sum w)^2 (Schied
 * et al. 2017). Where the estimate is already precise (converged or flat pixels, the
 * background) sigma is small and nothing is mixed in; where it is noisy, neighbours within a
 * few sigma are averaged. The label is the pixel-centre ray's, so hair strands and skin never
 * mix across a label edge, but strands do get filtered among strands.
 *
 * Each output pixel depends only on the input planes, so rows can run on any thread in any
 * order: the bytes do not depend on the thread count. */
#include "rt_denoise.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rt_internal.h"

#define DN_EPS_ALBEDO 0.02f /* demodulation floor (black and background pixels) */

rt_dn_params rt_dn_params_default(void)
{
    rt_dn_params p;
    p.iterations = 5;
    p.sigma_color = 4.0f;
    p.normal_power = 4.0f;
    p.sigma_depth = 0.02f;
    p.sigma_albedo = 0.1f;
    return p;
}

typedef struct dn_ctx {
    const rt_frame *f;
    const rt_dn_params *p;
    const float *alb;        /* demodulation albedo, floored, 3n */
    const float *in, *vin;   /* this pass: demodulated rgb (3n), variance (n) */
    float *out, *vout;
    const float *vguide;     /* 3 x 3 prefiltered variance of this pass's input */
    float *vblur;            /* written by the prefilter job */
    int step;
    int npow;                /* normal power as repeated squarings when a power of two, else -1 */
} dn_ctx;

static inline float lum(const float *c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

static void prefilter_row(void *ctx, int y, int thread)
{
    (void)thread;
    dn_ctx *c = ctx;
    int w = c->f->width, h = c->f->height;
    static const float k[3] = {0.25f, 0.5f, 0.25f};
    for (int x = 0; x < w; x++) {
        float s = 0, ws = 0;
        size_t p = (size_t)y * (size_t)w + (size_t)x;
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                int qx = x + dx, qy = y + dy;
                if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
                size_t q = (size_t)qy * (size_t)w + (size_t)qx;
                if (c->f->label[q] != c->f->label[p]) continue;
                float kw = k[dx + 1] * k[dy + 1];
                s += kw * c->vin[q];
                ws += kw;
            }
        c->vblur[p] = s / ws;
    }
}

static inline float normal_weight(const float *a, const float *b, float power, int npow)
{
    int za = a[0] == 0 && a[1] == 0 && a[2] == 0, zb = b[0] == 0 && b[1] == 0 && b[2] == 0;
    if (za || zb) return za == zb ? 1.0f : 0.0f;
    float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    if (d <= 0) return 0.0f;
    if (npow < 0) return powf(d, power);
    for (int i = 0; i < npow; i++) d *= d;
    return d;
}

static void atrous_row(void *ctx, int y, int thread)
{
    (void)thread;
    dn_ctx *c = ctx;
    const rt_frame *f = c->f;
    const rt_dn_params *pp = c->p;
    int w = f->width, h = f->height, step = c->step;
    static const float k[5] = {1.0f / 16, 1.0f / 4, 3.0f / 8, 1.0f / 4, 1.0f / 16};
    for (int x = 0; x < w; x++) {
        size_t p = (size_t)y * (size_t)w + (size_t)x;
        if (f->alpha[p] == 0) { /* the environment seen directly: no path noise, kept as is */
            memcpy(c->out + 3 * p, c->in + 3 * p, 3 * sizeof(float));
            c->vout[p] = c->vin[p];
            continue;
        }
        const float *cp = c->in + 3 * p, *np = f->normal + 3 * p, *ap = f->albedo + 3 * p;
        float lp = lum(cp), zp = f->depth[p];
        float sig = sqrtf(c->vguide[p]);
        float inv_l = sig > 0 ? 1.0f / (pp->sigma_color * sig) : 0.0f;
        float zs = pp->sigma_depth * zp;
        float sum[3] = {0, 0, 0}, ws = 0, vs = 0;
        for (int j = -2; j <= 2; j++) {
            int qy = y + j * step;
            if (qy < 0 || qy >= h) continue;
            for (int i = -2; i <= 2; i++) {
                int qx = x + i * step;
                if (qx < 0 || qx >= w) continue;
                size_t q = (size_t)qy * (size_t)w + (size_t)qx;
                float wgt;
                if (q == p) {
                    wgt = k[2] * k[2];
                } else {
                    if (f->label[q] != f->label[p] || f->alpha[q] == 0) continue;
                    if (sig <= 0) continue; /* an exact pixel takes nothing in */
                    float wn = normal_weight(np, f->normal + 3 * q, pp->normal_power, c->npow);
                    if (wn <= 0) continue;
                    const float *cq = c->in + 3 * q, *aq = f->albedo + 3 * q;
                    float dist = (float)step * sqrtf((float)(i * i + j * j));
                    float e = fabsf(lp - lum(cq)) * inv_l;
                    float dz = fabsf(zp - f->depth[q]);
                    if (dz > 0) e += zs > 0 ? dz / (zs * dist) : 1e30f;
                    e += (fabsf(ap[0] - aq[0]) + fabsf(ap[1] - aq[1]) + fabsf(ap[2] - aq[2])) /
                         pp->sigma_albedo;
                    if (e > 30.0f) continue;
                    wgt = k[i + 2] * k[j + 2] * wn * expf(-e);
                }
                const float *cq = c->in + 3 * q;
                sum[0] += wgt * cq[0];
                sum[1] += wgt * cq[1];
                sum[2] += wgt * cq[2];
                ws += wgt;
                vs += wgt * wgt * c->vin[q];
            }
        }
        float inv = 1.0f / ws;
        c->out[3 * p + 0] = sum[0] * inv;
        c->out[3 * p + 1] = sum[1] * inv;
        c->out[3 * p + 2] = sum[2] * inv;
        c->vout[p] = vs * inv * inv;
    }
}

static void run_rows(rt_device *dev, int h, rt_job_fn fn, dn_ctx *c)
{
    if (dev) {
        rt_pool_run(&dev->pool, h, fn, c);
    } else {
        for (int y = 0; y < h; y++) fn(c, y, 0);
    }
}

int rt_denoise(rt_frame *f, const rt_dn_params *p, rt_device *dev, sp_err *err)
{
    if (!f || !f->rgb || !f->variance) return sp_err_set(err, "rt_denoise: NULL frame");
    rt_dn_params def = rt_dn_params_default();
    if (!p) p = &def;
    if (p->iterations < 0 || p->iterations > 10 || !(p->sigma_color > 0) || !(p->normal_power >= 0) ||
        !(p->sigma_depth >= 0) || !(p->sigma_albedo > 0))
        return sp_err_set(err, "rt_denoise: bad parameters (iterations 0..10, sigmas > 0)");
    if (p->iterations == 0) return 0;
    size_t n = (size_t)f->width * (size_t)f->height;
    float *buf = malloc(sizeof(float) * (3 * n * 3 + 3 * n));
    if (!buf) return sp_err_set(err, "rt_denoise: out of memory");
    float *alb = buf, *a = buf + 3 * n, *b = buf + 6 * n, *va = buf + 9 * n, *vb = va + n, *vg = vb + n;
    for (size_t i = 0; i < n; i++) {
        float ad[3];
        for (size_t k = 0; k < 3; k++) {
            ad[k] = f->albedo[3 * i + k] > DN_EPS_ALBEDO ? f->albedo[3 * i + k] : DN_EPS_ALBEDO;
            alb[3 * i + k] = ad[k];
            a[3 * i + k] = f->rgb[3 * i + k] / ad[k];
        }
        float la = lum(ad);
        va[i] = f->variance[i] / (la * la);
    }
    int npow = -1;
    for (int e = 0; e <= 10; e++)
        if ((float)(1 << e) == p->normal_power) npow = e;
    if (p->normal_power == 0) npow = -1;
    dn_ctx c;
    memset(&c, 0, sizeof c);
    c.f = f;
    c.p = p;
    c.alb = alb;
    c.npow = npow;
    for (int it = 0; it < p->iterations; it++) {
        c.in = a;
        c.vin = va;
        c.vblur = vg;
        run_rows(dev, f->height, prefilter_row, &c);
        c.vguide = vg;
        c.out = b;
        c.vout = vb;
        c.step = 1 << it;
        run_rows(dev, f->height, atrous_row, &c);
        float *t = a; a = b; b = t;
        t = va; va = vb; vb = t;
    }
    for (size_t i = 0; i < 3 * n; i++) f->rgb[i] = a[i] * alb[i];
    free(buf);
    return 0;
}
