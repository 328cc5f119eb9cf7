/* rt_env: lat-long environment light with importance sampling.
 *
 * The map is treated as piecewise constant over its texels (lookup = nearest texel), which
 * makes the sampling pdf exact: a texel is chosen with probability proportional to its
 * luminance times sin(theta) of its row centre (the solid angle it covers: the piecewise-
 * constant 2D distribution with the sin(theta) weight), then a point is drawn uniformly in
 * (s, t) inside it. The solid-angle pdf is p_texel * w * h / (2 pi^2 sin theta).
 * Texels of zero luminance get a tiny floor so that every direction stays sampleable (MIS then
 * needs no special case for black regions).
 *
 * The texel is chosen as the usual marginal (row) and conditional (column in the row) pair, but
 * each with Walker's alias method (Vose's construction) instead of a CDF binary search: O(1),
 * and the memory touched is the small row table plus the tables of the few bright rows where
 * samples concentrate, so it stays in cache (the binary searches, and a single alias table
 * over all texels read at uniformly random places, were the renderer's top hotspot).
 * The index and the position inside the texel come from the same uniform number (its integer
 * and fractional parts: 24 bits are plenty for both). Radiance and probability of a texel sit
 * together in one 16-byte record, so lookup and pdf cost one cache line.
 * The tables are built once per map and reused for every render; rotation and exposure are
 * applied per render, outside. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rt_internal.h"

#define PI_D 3.14159265358979323846

static float lum(const float *c) { return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2]; }

/* rt_env_dir, also returning sin(theta) (rt_env_sample's pdf needs it too). */
static sp_v3 env_dir_st(float s, float t, float *sin_theta)
{
    float phi = 2.0f * SP_PI * (s - 0.5f), theta = SP_PI * t;
    float st = sinf(theta);
    *sin_theta = st;
    return sp_v3_make(sinf(phi) * st, cosf(theta), -cosf(phi) * st);
}

sp_v3 rt_env_dir(float s, float t)
{
    float st;
    return env_dir_st(s, t, &st);
}

void rt_env_st(sp_v3 d, float *s, float *t)
{
    float y = d.y < -1.0f ? -1.0f : (d.y > 1.0f ? 1.0f : d.y);
    *t = acosf(y) / SP_PI;
    *s = atan2f(d.x, -d.z) / (2.0f * SP_PI) + 0.5f;
}

static const rt_env_texel *texel_of(const rt_env *e, sp_v3 d)
{
    float s, t;
    rt_env_st(d, &s, &t);
    int x = (int)(s * (float)e->w), y = (int)(t * (float)e->h);
    x = x < 0 ? 0 : (x >= e->w ? e->w - 1 : x);
    y = y < 0 ? 0 : (y >= e->h ? e->h - 1 : y);
    return e->tex + (size_t)y * (size_t)e->w + (size_t)x;
}

rt_env *rt_env_new_constant(float r, float g, float b, sp_err *err)
{
    if (!(isfinite(r) && isfinite(g) && isfinite(b) && r >= 0 && g >= 0 && b >= 0)) {
        sp_err_set(err, "rt_env_new_constant: radiance must be finite and >= 0 (got %g %g %g)",
                   (double)r, (double)g, (double)b);
        return NULL;
    }
    rt_env *e = calloc(1, sizeof *e);
    if (e) e->tex = malloc(sizeof *e->tex);
    if (!e || !e->tex) {
        free(e);
        sp_err_set(err, "rt_env_new_constant: out of memory");
        return NULL;
    }
    e->tex[0].rgb[0] = r; e->tex[0].rgb[1] = g; e->tex[0].rgb[2] = b;
    e->tex[0].prob = 1.0f;
    e->w = e->h = 1;
    e->constant = 1;
    return e;
}

/* Vose's alias table for weights p[0..n) summing to total; p is overwritten. */
static void build_alias(double *p, size_t n, double total, rt_env_alias *out, uint32_t *small, uint32_t *large)
{
    size_t ns = 0, nl = 0;
    for (size_t i = 0; i < n; i++) {
        p[i] = p[i] / total * (double)n;
        if (p[i] < 1.0) small[ns++] = (uint32_t)i;
        else large[nl++] = (uint32_t)i;
    }
    while (ns && nl) {
        uint32_t sm = small[--ns], lg = large[nl - 1];
        out[sm].q = (float)p[sm];
        out[sm].alias = lg;
        p[lg] -= 1.0 - p[sm];
        if (p[lg] < 1.0) { nl--; small[ns++] = lg; }
    }
    while (nl) { uint32_t i = large[--nl]; out[i].q = 1.0f; out[i].alias = i; }
    while (ns) { uint32_t i = small[--ns]; out[i].q = 1.0f; out[i].alias = i; } /* rounding leftovers */
}

rt_env *rt_env_new_image(const float *rgb, int w, int h, sp_err *err)
{
    if (!rgb || w < 1 || h < 1 || (size_t)w * (size_t)h > 0x7fffffffu) {
        sp_err_set(err, "rt_env_new_image: need a non-empty image below 2^31 texels (got %dx%d)", w, h);
        return NULL;
    }
    size_t n = (size_t)w * (size_t)h;
    rt_env *e = calloc(1, sizeof *e);
    double *wt = malloc(n * sizeof(double));
    uint32_t *small = malloc(n * sizeof(uint32_t)), *large = malloc(n * sizeof(uint32_t));
    if (e) {
        e->tex = malloc(n * sizeof *e->tex);
        e->alias = malloc(n * sizeof *e->alias);
        e->row_alias = malloc((size_t)h * sizeof *e->row_alias);
    }
    if (!e || !e->tex || !e->alias || !e->row_alias || !wt || !small || !large) {
        rt_env_free(e);
        free(wt); free(small); free(large);
        sp_err_set(err, "rt_env_new_image: out of memory (%dx%d)", w, h);
        return NULL;
    }
    e->w = w;
    e->h = h;
    double maxl = 0;
    for (size_t i = 0; i < n; i++) {
        for (int c = 0; c < 3; c++) {
            float v = rgb[3 * i + (size_t)c];
            e->tex[i].rgb[c] = (v > 0.0f && v < 1e30f) ? v : 0.0f; /* NaN, inf and negatives out */
        }
        double l = lum(e->tex[i].rgb);
        if (l > maxl) maxl = l;
    }
    double floor_w = maxl > 0 ? maxl * 1e-6 : 1.0;
    double total = 0;
    for (int y = 0; y < h; y++) {
        double st = sin(PI_D * (y + 0.5) / h);
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * (size_t)w + (size_t)x;
            wt[i] = (lum(e->tex[i].rgb) + floor_w) * st;
            total += wt[i];
        }
    }
    for (size_t i = 0; i < n; i++) e->tex[i].prob = (float)(wt[i] / total);
    double *roww = malloc((size_t)h * sizeof(double));
    if (!roww) {
        rt_env_free(e);
        free(wt); free(small); free(large);
        sp_err_set(err, "rt_env_new_image: out of memory");
        return NULL;
    }
    for (int y = 0; y < h; y++) {
        double acc = 0;
        for (int x = 0; x < w; x++) acc += wt[(size_t)y * (size_t)w + (size_t)x];
        roww[y] = acc;
        size_t row = (size_t)y * (size_t)w;
        build_alias(wt + row, (size_t)w, acc, e->alias + row, small, large);
    }
    build_alias(roww, (size_t)h, total, e->row_alias, small, large);
    free(roww);
    free(wt); free(small); free(large);
    return e;
}

void rt_env_free(rt_env *e)
{
    if (!e) return;
    free(e->tex);
    free(e->alias);
    free(e->row_alias);
    free(e);
}

sp_v3 rt_env_lookup(const rt_env *e, sp_v3 d)
{
    const rt_env_texel *t = e->constant ? e->tex : texel_of(e, d);
    return sp_v3_make(t->rgb[0], t->rgb[1], t->rgb[2]);
}

static float solid_angle_pdf(const rt_env *e, float prob, float sin_theta)
{
    if (sin_theta < 1e-7f) return 0.0f;
    return prob * (float)e->w * (float)e->h / (2.0f * SP_PI * SP_PI * sin_theta);
}

sp_v3 rt_env_lookup_pdf(const rt_env *e, sp_v3 d, float *pdf)
{
    if (e->constant) {
        *pdf = 1.0f / (4.0f * SP_PI);
        return sp_v3_make(e->tex[0].rgb[0], e->tex[0].rgb[1], e->tex[0].rgb[2]);
    }
    const rt_env_texel *t = texel_of(e, d);
    *pdf = solid_angle_pdf(e, t->prob, sqrtf(fmaxf(0.0f, 1.0f - d.y * d.y)));
    return sp_v3_make(t->rgb[0], t->rgb[1], t->rgb[2]);
}

float rt_env_pdf(const rt_env *e, sp_v3 d)
{
    float pdf;
    rt_env_lookup_pdf(e, d, &pdf);
    return pdf;
}

sp_v3 rt_env_sample(const rt_env *e, const float u[4], sp_v3 *dir, float *pdf)
{
    if (e->constant) {
        float z = 1.0f - 2.0f * u[0], r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * SP_PI * u[1];
        *dir = sp_v3_make(r * cosf(phi), z, r * sinf(phi));
        *pdf = 1.0f / (4.0f * SP_PI);
        return sp_v3_make(e->tex[0].rgb[0], e->tex[0].rgb[1], e->tex[0].rgb[2]);
    }
    float fy = u[0] * (float)e->h, fx;
    int y = (int)fy;
    if (y >= e->h) y = e->h - 1;
    fy -= (float)y; /* fractional part: position inside the texel */
    if (u[1] >= e->row_alias[y].q) y = (int)e->row_alias[y].alias;
    const rt_env_alias *ra = e->alias + (size_t)y * (size_t)e->w;
    fx = u[2] * (float)e->w;
    int x = (int)fx;
    if (x >= e->w) x = e->w - 1;
    fx -= (float)x;
    if (u[3] >= ra[x].q) x = (int)ra[x].alias;
    size_t i = (size_t)y * (size_t)e->w + (size_t)x;
    fx = fminf(fmaxf(fx, 0.0f), 0.99999f);
    fy = fminf(fmaxf(fy, 0.0f), 0.99999f);
    float s = ((float)x + fx) / (float)e->w, t = ((float)y + fy) / (float)e->h, st;
    *dir = env_dir_st(s, t, &st);
    /* uniform in (s,t) inside the texel; dOmega = 2 pi^2 sin(theta) ds dt at the point */
    const rt_env_texel *tx = e->tex + i;
    *pdf = solid_angle_pdf(e, tx->prob, st);
    return sp_v3_make(tx->rgb[0], tx->rgb[1], tx->rgb[2]);
}

sp_v3 rt_env_lookup_smooth(const rt_env *e, sp_v3 d)
{
    if (e->constant) return sp_v3_make(e->tex[0].rgb[0], e->tex[0].rgb[1], e->tex[0].rgb[2]);
    float s, t;
    rt_env_st(d, &s, &t);
    float x = s * (float)e->w - 0.5f, y = t * (float)e->h - 0.5f;
    float fx = floorf(x), fy = floorf(y);
    float ax = x - fx, ay = y - fy;
    int x0 = (int)fx, y0 = (int)fy, x1 = x0 + 1, y1 = y0 + 1;
    x0 = ((x0 % e->w) + e->w) % e->w; /* the azimuth wraps, the poles clamp */
    x1 = ((x1 % e->w) + e->w) % e->w;
    y0 = y0 < 0 ? 0 : (y0 >= e->h ? e->h - 1 : y0);
    y1 = y1 < 0 ? 0 : (y1 >= e->h ? e->h - 1 : y1);
    const rt_env_texel *r0 = e->tex + (size_t)y0 * (size_t)e->w, *r1 = e->tex + (size_t)y1 * (size_t)e->w;
    const rt_env_texel *a = r0 + x0, *b = r0 + x1, *c = r1 + x0, *dd = r1 + x1;
    float r[3];
    for (int k = 0; k < 3; k++)
        r[k] = (1 - ay) * ((1 - ax) * a->rgb[k] + ax * b->rgb[k]) + ay * ((1 - ax) * c->rgb[k] + ax * dd->rgb[k]);
    return sp_v3_make(r[0], r[1], r[2]);
}
