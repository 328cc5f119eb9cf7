/* ap_raster: the template position of every texel of every appearance tile.
 *
 * Appearance is a function of where a point sits on the neutral head (template coordinates),
 * so that features land at anatomical places and noise is continuous across UV seams. The
 * maps, however, are images in ICT's UV tiles. This file bridges the two once per model:
 * every triangle of the parts a tile holds is scan-converted in UV space and each covered
 * texel centre stores the interpolated template position, the triangle's kind, label and
 * region bits. Uncovered texels next to islands are then filled from covered neighbours
 * (AP_DILATE rings), so bilinear lookups at island borders never blend in empty texels.
 *
 * The eyeballs share one UV layout in ICT, so the EYE tile is rasterised from the subject's
 * right eyeball only, with positions taken relative to that eye's centre and reflected to a
 * common frame; the same texture then serves both eyes.
 *
 * It also holds a synthetic stand-in surface (ap_surface_synthetic) with the same tile layout,
 * for tools and tests that run before a model file is built. */
#include "ap_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sp_labels.h"

#define AP_DILATE 4

static int ap_tile_of_kind(int kind)
{
    if (kind == AP_KIND_FACE) return AP_TILE_FACE;
    if (kind == AP_KIND_HEAD_NECK) return AP_TILE_HEAD;
    if (kind == AP_KIND_GUMS_TONGUE) return AP_TILE_MOUTH;
    if (kind >= AP_KIND_TOOTH0 && kind < AP_KIND_TOOTH0 + AP_N_TEETH) return AP_TILE_TEETH;
    if (kind == AP_KIND_EYEBALL_RIGHT) return AP_TILE_EYE;
    return -1;
}

int ap_tile_res(int tile, int resolution)
{
    int r = resolution;
    if (tile != AP_TILE_FACE) r = resolution / 2 < 512 ? resolution / 2 : 512;
    return r < 32 ? 32 : r;
}

static void ap_raster_tri(ap_rtile *t, const float *uv[3], const float *p[3], int kind, int label, int region)
{
    int W = t->w, H = t->h;
    float x[3], y[3];
    for (int k = 0; k < 3; k++) {
        x[k] = (uv[k][0] - (float)t->tile_u) * (float)W;
        y[k] = uv[k][1] * (float)H;
    }
    float area = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    if (fabsf(area) < 1e-12f) return;
    int x0 = (int)floorf(fminf(x[0], fminf(x[1], x[2]))), x1 = (int)ceilf(fmaxf(x[0], fmaxf(x[1], x[2])));
    int y0 = (int)floorf(fminf(y[0], fminf(y[1], y[2]))), y1 = (int)ceilf(fmaxf(y[0], fmaxf(y[1], y[2])));
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > W - 1) x1 = W - 1;
    if (y1 > H - 1) y1 = H - 1;
    float inv = 1.0f / area, eps = -1e-4f;
    for (int j = y0; j <= y1; j++)
        for (int i = x0; i <= x1; i++) {
            float px = (float)i + 0.5f, py = (float)j + 0.5f;
            float w0 = ((x[1] - px) * (y[2] - py) - (x[2] - px) * (y[1] - py)) * inv;
            float w1 = ((x[2] - px) * (y[0] - py) - (x[0] - px) * (y[2] - py)) * inv;
            float w2 = 1.0f - w0 - w1;
            if (w0 < eps || w1 < eps || w2 < eps) continue;
            ap_texel *tx = &t->tex[(size_t)j * (size_t)W + (size_t)i];
            for (int c = 0; c < 3; c++) tx->p[c] = w0 * p[0][c] + w1 * p[1][c] + w2 * p[2][c];
            tx->kind = (uint8_t)kind;
            tx->label = (uint8_t)label;
            tx->region = (uint8_t)region;
            tx->cov = 2;
        }
}

static void ap_dilate(ap_rtile *t)
{
    int W = t->w, H = t->h;
    for (int ring = 0; ring < AP_DILATE; ring++) {
        uint8_t mark = (uint8_t)(3 + ring);
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++) {
                ap_texel *tx = &t->tex[(size_t)j * (size_t)W + (size_t)i];
                if (tx->cov) continue;
                static const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
                for (int k = 0; k < 4; k++) {
                    int ii = i + di[k], jj = j + dj[k];
                    if (ii < 0 || jj < 0 || ii >= W || jj >= H) continue;
                    const ap_texel *n = &t->tex[(size_t)jj * (size_t)W + (size_t)ii];
                    if (n->cov && n->cov < mark) {
                        *tx = *n;
                        tx->cov = mark;
                        break;
                    }
                }
            }
    }
}

int ap_surface_raster(const ap_surface *s, int resolution, ap_raster **out, sp_err *err)
{
    *out = NULL;
    if (resolution < 64 || resolution > 4096)
        return sp_err_set(err, "appearance: resolution %d outside [64, 4096]", resolution);
    if (!s || s->nverts <= 0 || s->ntris <= 0 || !s->uv || !s->tmpl || !s->tris || !s->tri_kind || !s->tri_label)
        return sp_err_set(err, "appearance: empty or incomplete surface");
    ap_raster *r = calloc(1, sizeof *r);
    if (!r) return sp_err_set(err, "appearance: out of memory");
    r->resolution = resolution;
    r->anchors = s->anchors;
    /* UDIM tile of each map from its parts' UV centroid */
    double usum[AP_N_TILES] = {0};
    int ucount[AP_N_TILES] = {0};
    float tmin[AP_N_TEETH][3], tmax[AP_N_TEETH][3];
    for (int k = 0; k < AP_N_TEETH; k++)
        for (int c = 0; c < 3; c++) { tmin[k][c] = 1e30f; tmax[k][c] = -1e30f; }
    for (int f = 0; f < s->ntris; f++) {
        int tile = ap_tile_of_kind(s->tri_kind[f]);
        if (tile < 0) continue;
        for (int k = 0; k < 3; k++) {
            uint32_t v = s->tris[3 * f + k];
            if ((int)v >= s->nverts) { ap_raster_free(r); return sp_err_set(err, "appearance: triangle %d has vertex %u >= %d", f, v, s->nverts); }
            usum[tile] += s->uv[2 * v];
            ucount[tile]++;
            int tooth = s->tri_kind[f] - AP_KIND_TOOTH0;
            if (tile == AP_TILE_TEETH)
                for (int c = 0; c < 3; c++) {
                    float q = s->tmpl[3 * v + (uint32_t)c];
                    if (q < tmin[tooth][c]) tmin[tooth][c] = q;
                    if (q > tmax[tooth][c]) tmax[tooth][c] = q;
                }
        }
    }
    for (int k = 0; k < AP_N_TEETH; k++)
        for (int c = 0; c < 3; c++) {
            r->tooth_min[k][c] = tmin[k][c] < 1e29f ? tmin[k][c] : 0.0f;
            r->tooth_max[k][c] = tmax[k][c] > -1e29f ? tmax[k][c] : 0.0f;
        }
    for (int t = 0; t < AP_N_TILES; t++) {
        ap_rtile *rt = &r->tile[t];
        rt->tile_u = ucount[t] ? (int)floor(usum[t] / ucount[t]) : (t == AP_TILE_EYE ? 0 : t);
        rt->present = ucount[t] > 0;
        rt->w = rt->h = ap_tile_res(t, resolution);
        rt->tex = calloc((size_t)rt->w * (size_t)rt->h, sizeof *rt->tex);
        if (!rt->tex) { ap_raster_free(r); return sp_err_set(err, "appearance: out of memory"); }
    }
    for (int f = 0; f < s->ntris; f++) {
        if (s->tri_label[f] == SP_LABEL_LIP_UPPER || s->tri_label[f] == SP_LABEL_LIP_LOWER) r->has_lip_labels = 1;
        if (s->tri_region && (s->tri_region[f] & AP_REGION_BEARD)) r->has_beard_region = 1;
    }
    for (int f = 0; f < s->ntris; f++) {
        int tile = ap_tile_of_kind(s->tri_kind[f]);
        if (tile < 0) continue;
        const float *uv[3], *p[3];
        float pe[3][3];
        for (int k = 0; k < 3; k++) {
            uint32_t v = s->tris[3 * f + k];
            uv[k] = &s->uv[2 * v];
            p[k] = &s->tmpl[3 * v];
            if (tile == AP_TILE_EYE) { /* relative to the eye centre */
                for (int c = 0; c < 3; c++) pe[k][c] = p[k][c] - s->anchors.eye[0][c];
                p[k] = pe[k];
            }
        }
        ap_raster_tri(&r->tile[tile], uv, p, s->tri_kind[f], s->tri_label[f], s->tri_region ? s->tri_region[f] : 0);
    }
    for (int t = 0; t < AP_N_TILES; t++) {
        ap_rtile *rt = &r->tile[t];
        ap_dilate(rt);
        /* texel footprint in template metres, for the normal maps' height gradients */
        double sum = 0;
        long n = 0;
        for (int j = 0; j + 1 < rt->h; j += 4)
            for (int i = 0; i + 1 < rt->w; i += 4) {
                const ap_texel *a = &rt->tex[(size_t)j * (size_t)rt->w + (size_t)i], *b = &rt->tex[(size_t)j * (size_t)rt->w + (size_t)i + 1];
                if (a->cov != 2 || b->cov != 2 || a->kind != b->kind) continue;
                double dx = a->p[0] - b->p[0], dy = a->p[1] - b->p[1], dz = a->p[2] - b->p[2];
                double d = sqrt(dx * dx + dy * dy + dz * dz);
                if (d < 0.01) { sum += d; n++; }
            }
        rt->texel_m = n ? (float)(sum / (double)n) : 0.0005f;
        if (t == AP_TILE_FACE || t == AP_TILE_HEAD) {
            rt->geom = malloc(sizeof *rt->geom * (size_t)rt->w * (size_t)rt->h);
            if (!rt->geom) { ap_raster_free(r); return sp_err_set(err, "appearance: out of memory"); }
            for (size_t k = 0; k < (size_t)rt->w * (size_t)rt->h; k++)
                ap_geom_texel(&r->anchors, &rt->tex[k], r->has_lip_labels, r->has_beard_region, &rt->geom[k]);
        }
    }
    *out = r;
    return 0;
}

void ap_raster_free(ap_raster *r)
{
    if (!r) return;
    for (int t = 0; t < AP_N_TILES; t++) {
        free(r->tile[t].tex);
        free(r->tile[t].geom);
    }
    free(r);
}

int ap_raster_resolution(const ap_raster *r) { return r ? r->resolution : 0; }

/* ---- anchors from landmarks ------------------------------------------------------------ */

static void ap_cp3(float d[3], const float *s) { d[0] = s[0]; d[1] = s[1]; d[2] = s[2]; }

void ap_anchors_from_landmarks(const float lm[3 * 478], const float eye_centre[2][3], ap_anchors *a)
{
    memset(a, 0, sizeof *a);
    /* MediaPipe indices: subject's right eye outer 33 inner 133, left inner 362 outer 263;
     * nose tip 1; mouth corners 61 (right) 291 (left); lips 13/14; cheeks 205/425;
     * chin 152; forehead: between 10 (top of the face oval) and 9 (between the brows). */
    for (int e = 0; e < 2; e++) ap_cp3(a->eye[e], eye_centre[e]);
    ap_cp3(a->eye_outer[0], &lm[3 * 33]);
    ap_cp3(a->eye_inner[0], &lm[3 * 133]);
    ap_cp3(a->eye_outer[1], &lm[3 * 263]);
    ap_cp3(a->eye_inner[1], &lm[3 * 362]);
    ap_cp3(a->nose_tip, &lm[3 * 1]);
    ap_cp3(a->mouth_corner[0], &lm[3 * 61]);
    ap_cp3(a->mouth_corner[1], &lm[3 * 291]);
    for (int c = 0; c < 3; c++) a->lip_centre[c] = 0.5f * (lm[3 * 13 + c] + lm[3 * 14 + c]);
    ap_cp3(a->cheek[0], &lm[3 * 205]);
    ap_cp3(a->cheek[1], &lm[3 * 425]);
    ap_cp3(a->chin, &lm[3 * 152]);
    for (int c = 0; c < 3; c++) a->forehead[c] = 0.5f * (lm[3 * 10 + c] + lm[3 * 9 + c]);
    /* iris angular radius: rim points 469..472 of the right iris around the right eye centre */
    double ang = 0;
    for (int k = 469; k <= 472; k++) {
        double v[3], c[3];
        for (int i = 0; i < 3; i++) {
            v[i] = lm[3 * k + i] - eye_centre[0][i];
            c[i] = lm[3 * 468 + i] - eye_centre[0][i];
        }
        double dv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), dc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        double cs = (v[0] * c[0] + v[1] * c[1] + v[2] * c[2]) / (dv * dc + 1e-12);
        ang += acos(cs > 1 ? 1 : cs < -1 ? -1 : cs);
    }
    a->iris_angle = (float)(ang / 4.0);
    if (!(a->iris_angle > 0.2f && a->iris_angle < 1.2f)) a->iris_angle = 0.44f;
}

/* Face vertex nearest (x, y) in the x-y plane among the frontmost: the surface point there. */
static void ap_surface_point(const ap_surface *s, const float eye_centre[2][3], float x, float y, float out[3])
{
    float best = 1e30f;
    out[0] = x;
    out[1] = y;
    out[2] = 0;
    for (int f = 0; f < s->ntris; f++) {
        if (s->tri_kind[f] != AP_KIND_FACE) continue;
        const float *q = &s->tmpl[3 * s->tris[3 * f]];
        /* front points only: nothing 3 cm or more behind the eye centres */
        float d = (q[0] - x) * (q[0] - x) + (q[1] - y) * (q[1] - y);
        if (q[2] < eye_centre[0][2] - 0.03f) d += 1.0f;
        if (d < best) { best = d; memcpy(out, q, 3 * sizeof(float)); }
    }
}

void ap_anchors_from_geometry(const ap_surface *s, const float eye_centre[2][3], ap_anchors *a)
{
    memset(a, 0, sizeof *a);
    for (int e = 0; e < 2; e++) ap_cp3(a->eye[e], eye_centre[e]);
    float ex = 0.5f * fabsf(eye_centre[1][0] - eye_centre[0][0]), ey = 0.5f * (eye_centre[0][1] + eye_centre[1][1]);
    float iod = 2.0f * ex;
    float zmax = -1e30f;
    for (int f = 0; f < s->ntris; f++) {
        if (s->tri_kind[f] != AP_KIND_FACE) continue;
        const float *q = &s->tmpl[3 * s->tris[3 * f]];
        if (fabsf(q[0]) < 0.01f && q[1] < ey && q[1] > ey - 1.2f * iod && q[2] > zmax) { zmax = q[2]; ap_cp3(a->nose_tip, q); }
    }
    for (int e = 0; e < 2; e++) {
        float sx = eye_centre[e][0] < 0 ? -1.0f : 1.0f;
        ap_surface_point(s, eye_centre, eye_centre[e][0] + sx * 0.24f * iod, ey, a->eye_outer[e]);
        ap_surface_point(s, eye_centre, eye_centre[e][0] - sx * 0.24f * iod, ey, a->eye_inner[e]);
        ap_surface_point(s, eye_centre, sx * 0.40f * iod, ey - 1.12f * iod, a->mouth_corner[e]);
        ap_surface_point(s, eye_centre, sx * 0.75f * iod, ey - 0.62f * iod, a->cheek[e]);
    }
    ap_surface_point(s, eye_centre, 0.0f, ey - 1.12f * iod, a->lip_centre);
    ap_surface_point(s, eye_centre, 0.0f, ey - 1.85f * iod, a->chin);
    ap_surface_point(s, eye_centre, 0.0f, ey + 0.75f * iod, a->forehead);
    a->iris_angle = 0.44f; /* ~25 deg: ICT's limbus (0.6 cm) seen from its eye centre */
}

/* ---- synthetic stand-in surface -------------------------------------------------------- */

/* Grid patches: (n+1)^2 vertices over a UV rectangle, positions from a mapping function. */
typedef void (*ap_patch_fn)(float u, float v, const void *ctx, float p[3]);

typedef struct ap_synth {
    ap_surface s;
    float *uv, *tmpl;
    uint32_t *tris;
    uint8_t *kind, *label, *region;
    int nv, nt, cap_v, cap_t;
} ap_synth;

static void ap_face_pos(float u, float v, const void *ctx, float p[3])
{
    (void)ctx;
    float x = (u - 0.5f) * 0.17f, y = (v - 0.5f) * 0.24f;
    float q = 1.0f - (x / 0.10f) * (x / 0.10f) - (y / 0.14f) * (y / 0.14f);
    p[0] = x;
    p[1] = y;
    p[2] = 0.09f * sqrtf(q > 0.0f ? q : 0.0f);
}

static void ap_head_pos(float u, float v, const void *ctx, float p[3])
{
    (void)ctx;
    float th = 3.14159265f * (0.5f + u), y = (v - 0.5f) * 0.28f;
    p[0] = 0.095f * sinf(th);
    p[1] = y;
    p[2] = 0.095f * cosf(th) - 0.01f;
}

static void ap_eye_pos(float u, float v, const void *ctx, float p[3])
{
    const float *c = ctx;
    /* a hemisphere of radius 1.2 cm facing +z, UV by orthographic projection */
    float x = (u - 0.5f) * 2.0f, y = (v - 0.5f) * 2.0f, q = 1.0f - x * x - y * y;
    if (q < 0) { float l = sqrtf(x * x + y * y); x /= l; y /= l; q = 0; }
    p[0] = c[0] + 0.012f * x;
    p[1] = c[1] + 0.012f * y;
    p[2] = c[2] + 0.012f * sqrtf(q);
}

typedef struct ap_box_ctx {
    float c[3], size[3];
} ap_box_ctx;

static void ap_box_pos(float u, float v, const void *ctx, float p[3])
{
    const ap_box_ctx *b = ctx;
    float uu = u - floorf(u);
    p[0] = b->c[0] + (uu - 0.5f) * b->size[0];
    p[1] = b->c[1] + (v - 0.5f) * b->size[1];
    p[2] = b->c[2];
}

static int ap_synth_patch(ap_synth *S, int n, float u0, float v0, float u1, float v1, ap_patch_fn fn,
                          const void *ctx, int kind, int label)
{
    int nv = (n + 1) * (n + 1), nt = 2 * n * n;
    if (S->nv + nv > S->cap_v || S->nt + nt > S->cap_t) return -1;
    int base = S->nv;
    for (int j = 0; j <= n; j++)
        for (int i = 0; i <= n; i++) {
            float u = u0 + (u1 - u0) * (float)i / (float)n, v = v0 + (v1 - v0) * (float)j / (float)n;
            float *uv = &S->uv[2 * S->nv], *p = &S->tmpl[3 * S->nv];
            uv[0] = u;
            uv[1] = v;
            fn((u - u0) / (u1 - u0), (v - v0) / (v1 - v0), ctx, p);
            S->nv++;
        }
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            uint32_t a = (uint32_t)(base + j * (n + 1) + i), b = a + 1, c = a + (uint32_t)(n + 1), d = c + 1;
            uint32_t q[6] = {a, b, d, a, d, c};
            for (int k = 0; k < 2; k++) {
                memcpy(&S->tris[3 * S->nt], &q[3 * k], 3 * sizeof(uint32_t));
                S->kind[S->nt] = (uint8_t)kind;
                S->label[S->nt] = (uint8_t)label;
                S->region[S->nt] = 0;
                S->nt++;
            }
        }
    return 0;
}

int ap_surface_synthetic(ap_surface *out, void **storage, sp_err *err)
{
    memset(out, 0, sizeof *out);
    *storage = NULL;
    ap_synth *S = calloc(1, sizeof *S);
    if (!S) return sp_err_set(err, "appearance: out of memory");
    S->cap_v = 40000;
    S->cap_t = 80000;
    S->uv = malloc(sizeof(float) * 2 * (size_t)S->cap_v);
    S->tmpl = malloc(sizeof(float) * 3 * (size_t)S->cap_v);
    S->tris = malloc(sizeof(uint32_t) * 3 * (size_t)S->cap_t);
    S->kind = malloc((size_t)S->cap_t);
    S->label = malloc((size_t)S->cap_t);
    S->region = malloc((size_t)S->cap_t);
    if (!S->uv || !S->tmpl || !S->tris || !S->kind || !S->label || !S->region) {
        ap_surface_synthetic_free(S);
        return sp_err_set(err, "appearance: out of memory");
    }
    float z0 = 0.09f;
    float eyes[2][3] = {{-0.032f, 0.03f, z0 - 0.025f}, {0.032f, 0.03f, z0 - 0.025f}};
    int bad = 0;
    bad |= ap_synth_patch(S, 96, 0.0f, 0.0f, 1.0f, 1.0f, ap_face_pos, NULL, AP_KIND_FACE, SP_LABEL_SKIN);
    bad |= ap_synth_patch(S, 48, 1.0f, 0.0f, 2.0f, 1.0f, ap_head_pos, NULL, AP_KIND_HEAD_NECK, SP_LABEL_SCALP);
    bad |= ap_synth_patch(S, 48, 0.0f, 0.0f, 1.0f, 1.0f, ap_eye_pos, eyes[0], AP_KIND_EYEBALL_RIGHT, SP_LABEL_SCLERA_RIGHT);
    ap_box_ctx gum = {{0.0f, -0.03f, 0.06f}, {0.06f, 0.03f, 0}}, tongue = {{0.0f, -0.05f, 0.05f}, {0.05f, 0.03f, 0}};
    bad |= ap_synth_patch(S, 16, 2.0f, 0.5f, 3.0f, 1.0f, ap_box_pos, &gum, AP_KIND_GUMS_TONGUE, SP_LABEL_GUMS);
    bad |= ap_synth_patch(S, 16, 2.0f, 0.0f, 3.0f, 0.5f, ap_box_pos, &tongue, AP_KIND_GUMS_TONGUE, SP_LABEL_TONGUE);
    for (int k = 0; k < AP_N_TEETH; k++) {
        int col = k % 8, row = k / 8;
        int upper = k < 16, j = k % 16; /* position along the arch, 0 = subject's left molar */
        ap_box_ctx t = {{(7.5f - (float)j) * 0.004f, upper ? -0.028f : -0.036f, 0.06f}, {0.0035f, 0.008f, 0}};
        float u0 = 3.0f + (float)col / 8.0f, v0 = (float)row / 4.0f;
        bad |= ap_synth_patch(S, 4, u0 + 0.005f, v0 + 0.01f, u0 + 0.12f, v0 + 0.24f, ap_box_pos, &t,
                              AP_KIND_TOOTH0 + k, SP_LABEL_TEETH);
    }
    if (bad) {
        ap_surface_synthetic_free(S);
        return sp_err_set(err, "appearance: synthetic surface too large");
    }
    /* labels on the face sheet: lips, nose, eyelids by distance to the anchors */
    ap_anchors *a = &S->s.anchors;
    for (int e = 0; e < 2; e++) {
        float sx = e ? 1.0f : -1.0f;
        ap_cp3(a->eye[e], eyes[e]);
        float outer[3] = {sx * 0.046f, 0.03f, z0 - 0.02f}, inner[3] = {sx * 0.018f, 0.03f, z0 - 0.012f};
        ap_cp3(a->eye_outer[e], outer);
        ap_cp3(a->eye_inner[e], inner);
        float mc[3] = {sx * 0.025f, -0.045f, z0 - 0.01f}, ch[3] = {sx * 0.045f, -0.01f, z0 - 0.02f};
        ap_cp3(a->mouth_corner[e], mc);
        ap_cp3(a->cheek[e], ch);
    }
    float nose[3] = {0, -0.005f, z0}, lip[3] = {0, -0.045f, z0 - 0.005f}, chin[3] = {0, -0.085f, z0 - 0.03f},
          fh[3] = {0, 0.07f, z0 - 0.03f};
    ap_cp3(a->nose_tip, nose);
    ap_cp3(a->lip_centre, lip);
    ap_cp3(a->chin, chin);
    ap_cp3(a->forehead, fh);
    a->iris_angle = 0.55f;
    for (int f = 0; f < S->nt; f++) {
        if (S->kind[f] != AP_KIND_FACE) continue;
        float c[3] = {0, 0, 0};
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) c[i] += S->tmpl[3 * S->tris[3 * f + k] + (uint32_t)i] / 3.0f;
        float lx = (c[0] - lip[0]) / 0.026f, ly = (c[1] - lip[1]) / 0.011f;
        if (lx * lx + ly * ly < 1.0f) S->label[f] = c[1] > lip[1] ? SP_LABEL_LIP_UPPER : SP_LABEL_LIP_LOWER;
        float nx = (c[0] - nose[0]) / 0.018f, ny = (c[1] - nose[1] - 0.02f) / 0.04f;
        if (nx * nx + ny * ny < 1.0f) S->label[f] = SP_LABEL_NOSE;
        for (int e = 0; e < 2; e++) {
            float ex = (c[0] - eyes[e][0]) / 0.017f, ey = (c[1] - eyes[e][1]) / 0.009f;
            if (ex * ex + ey * ey < 1.0f) S->label[f] = e ? SP_LABEL_EYELID_LEFT : SP_LABEL_EYELID_RIGHT;
        }
        if (fabsf(c[0]) > 0.075f && fabsf(c[1]) < 0.03f) S->label[f] = c[0] > 0 ? SP_LABEL_EAR_LEFT : SP_LABEL_EAR_RIGHT;
        if (c[1] < -0.02f && fabsf(c[0]) < 0.06f && S->label[f] == SP_LABEL_SKIN) S->region[f] |= AP_REGION_BEARD;
    }
    S->s.nverts = S->nv;
    S->s.uv = S->uv;
    S->s.tmpl = S->tmpl;
    S->s.ntris = S->nt;
    S->s.tris = S->tris;
    S->s.tri_kind = S->kind;
    S->s.tri_label = S->label;
    S->s.tri_region = S->region;
    *out = S->s;
    *storage = S;
    return 0;
}

void ap_surface_synthetic_free(void *storage)
{
    ap_synth *S = storage;
    if (!S) return;
    free(S->uv);
    free(S->tmpl);
    free(S->tris);
    free(S->kind);
    free(S->label);
    free(S->region);
    free(S);
}
