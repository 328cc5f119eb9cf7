/* sc_env: HDRI loading, normalisation, the blurred backdrop and the cache; see sc_env.h.
 *
 * The blurred copy is box-averaged down to BLUR_W x BLUR_H, then filtered with four 3x3 box
 * passes (wrapping in longitude): a defocused-looking backdrop that keeps the map's colours and
 * brightness at a cost independent of the image size. Compositing looks it up bilinearly along
 * each pixel-centre camera ray, in the lat-long convention of rt.h. */
#include "sc_env.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "sp_math.h"
#include "sp_paths.h"

#define BLUR_W 128
#define BLUR_H 64
#define RT_ENV_TEXEL_BYTES 24

struct sc_env {
    char path[1024];
    int w, h; /* texels of the map (0 for a constant environment) */
    rt_env *env;
    float *blur; /* [3*BLUR_W*BLUR_H] or NULL */
};

int sc_hdri_path(const char *name, const char *const *dirs, int ndirs, char *out, size_t n, sp_err *err)
{
    static const char *const blender[] = {SP_BLENDER_HDRI_DIR};
    if (!dirs) {
        dirs = blender;
        ndirs = 1;
    }
    return sp_find_hdri(name, dirs, ndirs, out, n, err);
}

static float *blur_env(const float *rgb, int w, int h)
{
    float *a = calloc(3 * BLUR_W * BLUR_H, sizeof *a), *b = malloc(sizeof *b * 3 * BLUR_W * BLUR_H);
    if (!a || !b) { free(a); free(b); return NULL; }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int bx = x * BLUR_W / w, by = y * BLUR_H / h;
            for (int k = 0; k < 3; k++) a[3 * (by * BLUR_W + bx) + k] += rgb[3 * ((size_t)y * (size_t)w + (size_t)x) + (size_t)k];
        }
    for (int by = 0; by < BLUR_H; by++)
        for (int bx = 0; bx < BLUR_W; bx++) {
            int x0 = bx * w / BLUR_W, x1 = (bx + 1) * w / BLUR_W, y0 = by * h / BLUR_H, y1 = (by + 1) * h / BLUR_H;
            float cnt = (float)((x1 - x0) * (y1 - y0));
            for (int k = 0; k < 3; k++) a[3 * (by * BLUR_W + bx) + k] /= cnt > 0 ? cnt : 1.0f;
        }
    for (int pass = 0; pass < 4; pass++) {
        for (int y = 0; y < BLUR_H; y++)
            for (int x = 0; x < BLUR_W; x++)
                for (int k = 0; k < 3; k++) {
                    float sum = 0;
                    int n = 0;
                    for (int dy = -1; dy <= 1; dy++) {
                        int yy = y + dy;
                        if (yy < 0 || yy >= BLUR_H) continue;
                        for (int dx = -1; dx <= 1; dx++) {
                            int xx = (x + dx + BLUR_W) % BLUR_W;
                            sum += a[3 * (yy * BLUR_W + xx) + k];
                            n++;
                        }
                    }
                    b[3 * (y * BLUR_W + x) + k] = sum / (float)n;
                }
        float *t = a;
        a = b;
        b = t;
    }
    free(b);
    return a;
}

/* Scales to a mean luminance of 1 (weights: the solid angle of a lat-long row). */
static void normalise(float *rgb, int w, int h)
{
    double lum = 0, wsum = 0;
    for (int y = 0; y < h; y++) {
        double sw = sin(3.14159265 * ((double)y + 0.5) / (double)h);
        for (int x = 0; x < w; x++) {
            const float *q = &rgb[3 * ((size_t)y * (size_t)w + (size_t)x)];
            lum += sw * (0.2126 * q[0] + 0.7152 * q[1] + 0.0722 * q[2]);
            wsum += sw;
        }
    }
    float sc = lum > 0 ? (float)(wsum / lum) : 1.0f;
    for (size_t k = 0; k < 3 * (size_t)w * (size_t)h; k++) rgb[k] = sc * rgb[k];
}

sc_env *sc_env_load(const char *path, unsigned flags, sp_err *err)
{
    int w, h, c;
    float *data = NULL;
    if (img_read_float(path, &w, &h, &c, &data, err)) {
        sp_err_mark_input(err); /* the file named is missing or corrupt */
        return NULL;
    }
    float *rgb = data;
    if (c != 3) {
        rgb = malloc(sizeof *rgb * 3 * (size_t)w * (size_t)h);
        if (!rgb) { free(data); sp_err_set(err, "%s: out of memory", path); return NULL; }
        for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
            for (int k = 0; k < 3; k++) rgb[3 * i + (size_t)k] = data[i * (size_t)c + (size_t)(k < c ? k : 0)];
        free(data);
    }
    sc_env *e = calloc(1, sizeof *e);
    if (!e) { free(rgb); sp_err_set(err, "%s: out of memory", path); return NULL; }
    snprintf(e->path, sizeof e->path, "%s", path);
    e->w = w;
    e->h = h;
    if (flags & SC_ENV_NORMALISE) normalise(rgb, w, h);
    e->env = rt_env_new_image(rgb, w, h, err);
    if (e->env && (flags & SC_ENV_BLUR)) e->blur = blur_env(rgb, w, h);
    free(rgb);
    if (!e->env) {
        sp_err_prefix(err, "%s", path);
        sp_err_mark_input(err); /* e.g. negative or non-finite values */
        free(e);
        return NULL;
    }
    if ((flags & SC_ENV_BLUR) && !e->blur) {
        sc_env_free(e);
        sp_err_set(err, "%s: out of memory", path);
        return NULL;
    }
    return e;
}

sc_env *sc_env_constant(float r, float g, float b, sp_err *err)
{
    sc_env *e = calloc(1, sizeof *e);
    if (!e) {
        sp_err_set(err, "out of memory (environment)");
        return NULL;
    }
    if (!(e->env = rt_env_new_constant(r, g, b, err))) {
        free(e);
        return NULL;
    }
    return e;
}

void sc_env_free(sc_env *e)
{
    if (!e) return;
    rt_env_free(e->env);
    free(e->blur);
    free(e);
}

const rt_env *sc_env_rt(const sc_env *e) { return e->env; }
const char *sc_env_path(const sc_env *e) { return e->path; }

void sc_env_composite_blur(const sc_env *e, rt_frame *f, const rt_camera *c, float rot_deg, float ev)
{
    const float *blur = e->blur;
    if (!blur) return;
    float ca = cosf(-rot_deg * SP_DEG2RAD), sa = sinf(-rot_deg * SP_DEG2RAD), gain = exp2f(ev);
    for (int y = 0; y < f->height; y++)
        for (int x = 0; x < f->width; x++) {
            size_t i = (size_t)y * (size_t)f->width + (size_t)x;
            float a = f->alpha[i];
            if (a >= 1.0f) continue;
            float dc[3] = {((float)x + 0.5f - c->cx) / c->fx, ((float)y + 0.5f - c->cy) / c->fy, 1.0f};
            float d[3];
            for (int k = 0; k < 3; k++) d[k] = c->R[0][k] * dc[0] + c->R[1][k] * dc[1] + c->R[2][k] * dc[2];
            float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            float lx = (ca * d[0] + sa * d[2]) / l, ly = d[1] / l, lz = (-sa * d[0] + ca * d[2]) / l;
            float theta = acosf(ly < -1 ? -1 : ly > 1 ? 1 : ly), phi = atan2f(lx, -lz);
            float s = phi / (2.0f * SP_PI) + 0.5f, t = theta / SP_PI;
            float fx = s * BLUR_W - 0.5f, fy = t * BLUR_H - 0.5f;
            int x0 = (int)floorf(fx), y0 = (int)floorf(fy);
            float wx = fx - (float)x0, wy = fy - (float)y0;
            for (int k = 0; k < 3; k++) {
                float v = 0;
                for (int j = 0; j < 4; j++) {
                    int xx = ((x0 + (j & 1)) % BLUR_W + BLUR_W) % BLUR_W;
                    int yy = y0 + (j >> 1);
                    yy = yy < 0 ? 0 : yy >= BLUR_H ? BLUR_H - 1 : yy;
                    float wgt = ((j & 1) ? wx : 1 - wx) * ((j >> 1) ? wy : 1 - wy);
                    v += wgt * blur[3 * (yy * BLUR_W + xx) + k];
                }
                f->rgb[3 * i + (size_t)k] += (1.0f - a) * v * gain;
            }
        }
}

/* The cache is a least-recently-used list bounded by bytes (and by an entry count): each get
 * moves its entry to the end; a load evicts from the front until the new map fits. The map
 * just returned is never evicted by its own load, so one map larger than the bound still works
 * (the bound is then exceeded by that one map alone). A caller holds at most one entry at a
 * time: the next get may free the previous one. */
struct sc_env_cache {
    sc_env **slot; /* [cap], least recently used first */
    size_t *bytes;
    int n, cap;
    size_t used, budget, peak;
    unsigned flags;
};

size_t sc_env_bytes(const sc_env *e)
{
    size_t b = sizeof *e + (e->blur ? sizeof *e->blur * 3 * BLUR_W * BLUR_H : 0);
    /* rt_env's own layout (render/rt_env.c): a 16-byte texel record (radiance and
     * probability) and an 8-byte alias entry per texel, an 8-byte row alias entry per row */
    return b + (size_t)e->w * (size_t)e->h * RT_ENV_TEXEL_BYTES + (size_t)e->h * 8;
}

sc_env_cache *sc_env_cache_new(int capacity, unsigned flags)
{
    sc_env_cache *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->cap = capacity < 1 ? 1 : capacity;
    c->flags = flags;
    c->budget = SC_ENV_CACHE_DEFAULT_BYTES;
    c->slot = calloc((size_t)c->cap, sizeof *c->slot);
    c->bytes = calloc((size_t)c->cap, sizeof *c->bytes);
    if (!c->slot || !c->bytes) { free(c->slot); free(c->bytes); free(c); return NULL; }
    return c;
}

void sc_env_cache_free(sc_env_cache *c)
{
    if (!c) return;
    for (int i = 0; i < c->n; i++) sc_env_free(c->slot[i]);
    free(c->slot);
    free(c->bytes);
    free(c);
}

static void evict_front(sc_env_cache *c)
{
    sc_env_free(c->slot[0]);
    c->used -= c->bytes[0];
    memmove(c->slot, c->slot + 1, sizeof c->slot[0] * (size_t)(c->n - 1));
    memmove(c->bytes, c->bytes + 1, sizeof c->bytes[0] * (size_t)(c->n - 1));
    c->n--;
}

void sc_env_cache_set_budget(sc_env_cache *c, size_t bytes)
{
    c->budget = bytes;
    while (c->n > 1 && c->used > c->budget) evict_front(c);
}

size_t sc_env_cache_bytes(const sc_env_cache *c) { return c->used; }
size_t sc_env_cache_peak_bytes(const sc_env_cache *c) { return c->peak; }
int sc_env_cache_count(const sc_env_cache *c) { return c->n; }

const sc_env *sc_env_cache_get(sc_env_cache *c, const char *path, sp_err *err)
{
    for (int i = 0; i < c->n; i++)
        if (!strcmp(c->slot[i]->path, path)) { /* hit: now the most recently used */
            sc_env *e = c->slot[i];
            size_t b = c->bytes[i];
            memmove(c->slot + i, c->slot + i + 1, sizeof c->slot[0] * (size_t)(c->n - 1 - i));
            memmove(c->bytes + i, c->bytes + i + 1, sizeof c->bytes[0] * (size_t)(c->n - 1 - i));
            c->slot[c->n - 1] = e;
            c->bytes[c->n - 1] = b;
            return e;
        }
    /* drop the previous entries first when a map is known to be large? its size is unknown
     * until decoded; evict after loading, before inserting */
    sc_env *e = sc_env_load(path, c->flags, err);
    if (!e) return NULL;
    size_t b = sc_env_bytes(e);
    while (c->n > 0 && (c->n == c->cap || c->used + b > c->budget)) evict_front(c);
    c->slot[c->n] = e;
    c->bytes[c->n++] = b;
    c->used += b;
    if (c->used > c->peak) c->peak = c->used;
    return e;
}
