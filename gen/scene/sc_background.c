/* sc_background: photo crops and procedural textures behind the head; see sc_background.h.
 *
 * The value noise is a lattice of hashed values in [0,1] with smoothstep interpolation, summed
 * over octaves of doubling frequency and halving amplitude and renormalised to [0,1]; each
 * octave has its own lattice (the seed hashed with the octave). */
#include "sc_background.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "sp_math.h"

struct sc_bg_image {
    int w, h;
    float *rgb; /* 3*w*h, linear */
};

static float srgb_to_linear(float v)
{
    v = v < 0 ? 0 : v > 1 ? 1 : v;
    return v <= 0.04045f ? v / 12.92f : powf((v + 0.055f) / 1.055f, 2.4f);
}

static int is_srgb_file(const char *path)
{
    static const char *const exts[] = {".png", ".jpg", ".jpeg", ".tif", ".tiff", NULL};
    size_t n = strlen(path);
    for (int i = 0; exts[i]; i++) {
        size_t k = strlen(exts[i]);
        if (n <= k) continue;
        int eq = 1;
        for (size_t j = 0; j < k && eq; j++) {
            char a = path[n - k + j];
            if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
            eq = a == exts[i][j];
        }
        if (eq) return 1;
    }
    return 0;
}

/* Decodes and validates; *rgb (3 channels, reduced, linear) malloc'd. */
static int load_rgb(const char *path, int *ow, int *oh, float **orgb, sp_err *err)
{
    int w = 0, h = 0, c = 0;
    float *data = NULL;
    if (img_read_float(path, &w, &h, &c, &data, err)) {
        sp_err_mark_input(err);
        return sp_err_prefix(err, "background.images");
    }
    if (w <= 0 || h <= 0 || c < 1) {
        free(data);
        return sp_err_input(err, "background.images: %s: empty image (%d x %d pixels, %d channels)", path, w, h, c);
    }
    size_t n = (size_t)w * (size_t)h * (size_t)c;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(data[i]) || data[i] < 0) {
            size_t px = i / (size_t)c;
            float v = data[i];
            free(data);
            return sp_err_input(err, "background.images: %s: pixel (%zu, %zu) is %g; expected finite values >= 0",
                                path, px % (size_t)w, px / (size_t)w, (double)v);
        }
    int f = 1;
    while ((w + f - 1) / f > SC_BG_MAX_SIDE || (h + f - 1) / f > SC_BG_MAX_SIDE) f++;
    int rw = w / f > 0 ? w / f : 1, rh = h / f > 0 ? h / f : 1;
    float *rgb = calloc(3 * (size_t)rw * (size_t)rh, sizeof *rgb);
    if (!rgb) {
        free(data);
        return sp_err_set(err, "%s: out of memory", path);
    }
    int srgb = is_srgb_file(path);
    for (int y = 0; y < rh; y++)
        for (int x = 0; x < rw; x++)
            for (int k = 0; k < 3; k++) {
                int ch = c >= 3 ? k : 0;
                float sum = 0;
                for (int dy = 0; dy < f; dy++)
                    for (int dx = 0; dx < f; dx++) {
                        int sx = x * f + dx < w ? x * f + dx : w - 1, sy = y * f + dy < h ? y * f + dy : h - 1;
                        float v = data[((size_t)sy * (size_t)w + (size_t)sx) * (size_t)c + (size_t)ch];
                        sum += srgb ? srgb_to_linear(v) : v;
                    }
                rgb[3 * ((size_t)y * (size_t)rw + (size_t)x) + (size_t)k] = sum / (float)(f * f);
            }
    free(data);
    *ow = rw;
    *oh = rh;
    *orgb = rgb;
    return 0;
}

sc_bg_image *sc_bg_image_load(const char *path, sp_err *err)
{
    sc_bg_image *im = calloc(1, sizeof *im);
    if (!im) { sp_err_set(err, "out of memory"); return NULL; }
    if (load_rgb(path, &im->w, &im->h, &im->rgb, err)) { free(im); return NULL; }
    return im;
}

void sc_bg_image_free(sc_bg_image *im)
{
    if (!im) return;
    free(im->rgb);
    free(im);
}

void sc_bg_image_size(const sc_bg_image *im, int *w, int *h)
{
    *w = im->w;
    *h = im->h;
}

int sc_bg_image_check(const char *path, sp_err *err)
{
    int w, h;
    float *rgb = NULL;
    if (load_rgb(path, &w, &h, &rgb, err)) return -1;
    free(rgb);
    return 0;
}

void sc_bg_crop(int iw, int ih, int ow, int oh, double zoom, const double pos[2], double rect[4])
{
    double a = (double)ow / (double)oh, cw, chh;
    if ((double)iw / (double)ih > a) { chh = ih; cw = ih * a; }
    else { cw = iw; chh = iw / a; }
    if (zoom < 1) zoom = 1;
    cw /= zoom;
    chh /= zoom;
    rect[0] = pos[0] * ((double)iw - cw);
    rect[1] = pos[1] * ((double)ih - chh);
    rect[2] = cw;
    rect[3] = chh;
}

void sc_bg_fill_image(const sc_bg_image *im, double zoom, const double pos[2], float *out, int w, int h)
{
    double r[4];
    sc_bg_crop(im->w, im->h, w, h, zoom, pos, r);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double fx = r[0] + ((double)x + 0.5) / w * r[2] - 0.5, fy = r[1] + ((double)y + 0.5) / h * r[3] - 0.5;
            int x0 = (int)floor(fx), y0 = (int)floor(fy);
            float wx = (float)(fx - x0), wy = (float)(fy - y0);
            for (int k = 0; k < 3; k++) {
                float v = 0;
                for (int j = 0; j < 4; j++) {
                    int xx = x0 + (j & 1), yy = y0 + (j >> 1);
                    xx = xx < 0 ? 0 : xx >= im->w ? im->w - 1 : xx;
                    yy = yy < 0 ? 0 : yy >= im->h ? im->h - 1 : yy;
                    float wgt = ((j & 1) ? wx : 1 - wx) * ((j >> 1) ? wy : 1 - wy);
                    v += wgt * im->rgb[3 * ((size_t)yy * (size_t)im->w + (size_t)xx) + (size_t)k];
                }
                out[3 * ((size_t)y * (size_t)w + (size_t)x) + (size_t)k] = v;
            }
        }
}

static uint64_t mix64(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static float lattice(uint64_t seed, int64_t ix, int64_t iy)
{
    uint64_t hsh = mix64(seed ^ mix64((uint64_t)ix * 0x8cb92ba72f3d8dd7ull ^ (uint64_t)iy));
    return (float)(hsh >> 40) * 0x1p-24f;
}

static float value_noise(uint64_t seed, float x, float y)
{
    float fx = floorf(x), fy = floorf(y);
    int64_t ix = (int64_t)fx, iy = (int64_t)fy;
    float tx = x - fx, ty = y - fy;
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    float a = lattice(seed, ix, iy), b = lattice(seed, ix + 1, iy);
    float c = lattice(seed, ix, iy + 1), d = lattice(seed, ix + 1, iy + 1);
    return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

void sc_bg_fill_texture(const sc_bg_texture *t, float *out, int w, int h)
{
    float ca = cosf(t->angle_deg * SP_DEG2RAD), sa = sinf(t->angle_deg * SP_DEG2RAD);
    /* gradient: the projection of the image's corners bounds the ramp */
    float pmin = 0, pmax = 0;
    for (int j = 0; j < 4; j++) {
        float cx = (j & 1) ? (float)w / (float)h : 0, cy = (j >> 1) ? 1.0f : 0;
        float p = ca * cx + sa * cy;
        if (!j || p < pmin) pmin = p;
        if (!j || p > pmax) pmax = p;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float u = ((float)x + 0.5f) / (float)h, v = ((float)y + 0.5f) / (float)h;
            float ru = ca * u + sa * v, rv = -sa * u + ca * v, m;
            switch (t->kind) {
            case SC_TEX_STRIPES: m = (float)((int64_t)floorf(ru * t->scale) & 1); break;
            case SC_TEX_CHECKS: m = (float)(((int64_t)floorf(ru * t->scale) + (int64_t)floorf(rv * t->scale)) & 1); break;
            case SC_TEX_GRADIENT: m = pmax > pmin ? (ru - pmin) / (pmax - pmin) : 0; break;
            default: {
                float sum = 0, amp = 1, norm = 0, fq = t->scale;
                for (int o = 0; o < 5; o++) {
                    sum += amp * value_noise(mix64(t->seed + (uint64_t)o), u * fq, v * fq);
                    norm += amp;
                    amp *= 0.5f;
                    fq *= 2;
                }
                m = sum / norm;
            }
            }
            for (int k = 0; k < 3; k++)
                out[3 * ((size_t)y * (size_t)w + (size_t)x) + (size_t)k] = t->color[k] + (t->color2[k] - t->color[k]) * m;
        }
}

void sc_bg_composite(rt_frame *f, const float *bg)
{
    size_t n = (size_t)f->width * (size_t)f->height;
    for (size_t i = 0; i < n; i++) {
        float a = f->alpha[i];
        if (a >= 1.0f) continue;
        for (int k = 0; k < 3; k++) f->rgb[3 * i + (size_t)k] += (1.0f - a) * bg[3 * i + (size_t)k];
    }
}

struct sc_bg_cache {
    char path[1024];
    sc_bg_image *im;
};

sc_bg_cache *sc_bg_cache_new(void) { return calloc(1, sizeof(sc_bg_cache)); }

void sc_bg_cache_free(sc_bg_cache *c)
{
    if (!c) return;
    sc_bg_image_free(c->im);
    free(c);
}

const sc_bg_image *sc_bg_cache_get(sc_bg_cache *c, const char *path, sp_err *err)
{
    if (c->im && !strcmp(c->path, path)) return c->im;
    sc_bg_image_free(c->im);
    c->im = NULL;
    c->path[0] = '\0';
    if (!(c->im = sc_bg_image_load(path, err))) return NULL;
    snprintf(c->path, sizeof c->path, "%s", path);
    return c->im;
}
