/* ap_maps: the procedural maps of one sample - skin, eyes, teeth, gums and tongue.
 *
 * Every texel is a function of its template position (from the raster), the sample's
 * parameters and a seed; nothing depends on evaluation order, so the maps are deterministic.
 *
 * Skin colour never leaves the chromophore model: spatial variation changes the melanin
 * multiplier and the blood fraction per texel (freckles and moles are melanin, flush and lips
 * are blood, dark eye surrounds are both), and the colour is read from a 2D table of the
 * spectral model over (log melanin multiplier, log blood) built once per sample for its
 * eumelanin share and oxygenation - so a freckle on type II skin and one on type V skin have
 * the colours the same chromophore change gives them. Only stubble (hair in the skin) and the
 * sallow shift of age are applied as filters after the table.
 *
 * Detail is a height field in metres (pores ~20 um deep, fine wrinkles, forehead lines,
 * crow's feet, nasolabial folds) turned into a tangent-space normal map by central differences
 * over the texel footprint in template metres, so the slopes are physical whatever the
 * resolution. Noise is 3D value noise over template space with a 32-bit integer hash. */
#include "ap_internal.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sp_labels.h"

/* ---- noise ----------------------------------------------------------------------------- */

static inline uint32_t ap_h32(uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

static inline uint32_t ap_hash3i(int x, int y, int z, uint32_t seed)
{
    return ap_h32((uint32_t)x * 0x8da6b343u ^ (uint32_t)y * 0xd8163841u ^ (uint32_t)z * 0xcb1ab31fu ^ seed);
}

static inline float ap_u01(uint32_t h) { return (float)(h >> 8) * 0x1p-24f; }

static inline float ap_fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

/* Value noise in [0,1): lattice values from a 1024-entry table indexed through a fixed
 * permutation (period 1024 cells, i.e. 0.7 m at the finest 0.7 mm scale: no visible repeat on
 * a head); the seed offsets the lattice, so different seeds give unrelated fields. */
#define AP_NP 1024
static uint16_t k_perm[2 * AP_NP];
static float k_val[AP_NP];
static pthread_once_t k_noise_once = PTHREAD_ONCE_INIT;

/* deterministic constant tables (same for every process), built once on first use */
static void ap_noise_build(void)
{
    sp_rng r = sp_rng_make(0x5eed5eedull, 0xa11ce);
    uint16_t p[AP_NP];
    for (int i = 0; i < AP_NP; i++) p[i] = (uint16_t)i;
    for (int i = AP_NP - 1; i > 0; i--) {
        uint32_t j = sp_rng_below(&r, (uint32_t)i + 1);
        uint16_t t = p[i]; p[i] = p[j]; p[j] = t;
    }
    for (int i = 0; i < 2 * AP_NP; i++) k_perm[i] = p[i & (AP_NP - 1)];
    for (int i = 0; i < AP_NP; i++) k_val[i] = sp_rng_f01(&r);
}

static void ap_noise_init(void)
{
    pthread_once(&k_noise_once, ap_noise_build);
}

static float ap_noise(float x, float y, float z, uint32_t seed)
{
    x += (float)(seed & 1023u) * 0.618f;
    y += (float)((seed >> 10) & 1023u) * 0.618f;
    z += (float)((seed >> 20) & 1023u) * 0.618f;
    float fx = floorf(x), fy = floorf(y), fz = floorf(z);
    int ix = (int)fx & (AP_NP - 1), iy = (int)fy & (AP_NP - 1), iz = (int)fz & (AP_NP - 1);
    float tx = ap_fade(x - fx), ty = ap_fade(y - fy), tz = ap_fade(z - fz);
    int a = k_perm[ix] + iy, b = k_perm[ix + 1] + iy;
    int aa = k_perm[a & (2 * AP_NP - 1)] + iz, ab = k_perm[(a + 1) & (2 * AP_NP - 1)] + iz;
    int ba = k_perm[b & (2 * AP_NP - 1)] + iz, bb = k_perm[(b + 1) & (2 * AP_NP - 1)] + iz;
#define V(i) k_val[k_perm[(i) & (2 * AP_NP - 1)] & (AP_NP - 1)]
    float x00 = V(aa) + (V(ba) - V(aa)) * tx, x10 = V(ab) + (V(bb) - V(ab)) * tx;
    float x01 = V(aa + 1) + (V(ba + 1) - V(aa + 1)) * tx, x11 = V(ab + 1) + (V(bb + 1) - V(ab + 1)) * tx;
#undef V
    float y0 = x00 + (x10 - x00) * ty, y1 = x01 + (x11 - x01) * ty;
    return y0 + (y1 - y0) * tz;
}

/* fbm in [-1, 1] (approximately), octaves halving in scale. */
static float ap_fbm(const float p[3], float scale, int oct, uint32_t seed)
{
    float s = 0, a = 0.5f, f = 1.0f / scale, norm = 0;
    for (int o = 0; o < oct; o++) {
        s += a * (2.0f * ap_noise(p[0] * f, p[1] * f, p[2] * f, seed + 977u * (uint32_t)o) - 1.0f);
        norm += a;
        a *= 0.5f;
        f *= 2.03f;
    }
    return s / norm;
}

/* Sparse round spots: each cell of size `cell` holds a spot with probability density; returns
 * the strongest spot coverage at p in [0,1]. */
static float ap_spots(const float p[3], float cell, float density, float rmin, float rmax, uint32_t seed)
{
    if (density <= 0.0f) return 0.0f;
    float q[3] = {p[0] / cell, p[1] / cell, p[2] / cell};
    /* radii are at most half a cell, so only the 2x2x2 cells nearest p can reach it */
    int c[3];
    for (int k = 0; k < 3; k++) {
        float f = floorf(q[k]);
        c[k] = (int)f - (q[k] - f < 0.5f ? 1 : 0);
    }
    float best = 0.0f;
    for (int dz = 0; dz <= 1; dz++)
        for (int dy = 0; dy <= 1; dy++)
            for (int dx = 0; dx <= 1; dx++) {
                uint32_t h = ap_hash3i(c[0] + dx, c[1] + dy, c[2] + dz, seed);
                if (ap_u01(h) >= density) continue;
                uint32_t h2 = ap_h32(h ^ 0x9e3779b9u), h3 = ap_h32(h2), h4 = ap_h32(h3), h5 = ap_h32(h4);
                float sx = (float)(c[0] + dx) + ap_u01(h2), sy = (float)(c[1] + dy) + ap_u01(h3),
                      sz = (float)(c[2] + dz) + ap_u01(h4);
                float r = rmin + (rmax - rmin) * ap_u01(h5);
                float ddx = q[0] - sx, ddy = q[1] - sy, ddz = q[2] - sz;
                float d2 = ddx * ddx + ddy * ddy + ddz * ddz;
                if (d2 >= r * r) continue;
                float v = 1.0f - (sqrtf(d2) - 0.5f * r) / (0.5f * r);
                v = v > 1 ? 1 : v;
                float inten = 0.5f + 0.5f * ap_u01(h5 * 2654435761u);
                if (v * inten > best) best = v * inten;
            }
    return best;
}

/* exp(x) for x <= 0, flushing far tails to 0 (expf's underflow path is slow) */
static inline float ap_expn(float x) { return x < -16.0f ? 0.0f : expf(x); }

static inline float ap_g(const float p[3], const float c[3], float r)
{
    float dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
    return ap_expn(-(dx * dx + dy * dy + dz * dz) / (r * r));
}

static inline float ap_smooth(float a, float b, float x)
{
    float t = (x - a) / (b - a);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return t * t * (3.0f - 2.0f * t);
}

static inline float ap_clampf(float x, float lo, float hi) { return x < lo ? lo : x > hi ? hi : x; }

/* ---- skin colour table ----------------------------------------------------------------- */

#define AP_LUT_N 16
#define AP_LUT_MMIN 0.35f /* melanin multiplier range */
#define AP_LUT_MMAX 8.0f
#define AP_LUT_BMIN 0.002f
#define AP_LUT_BMAX 0.30f

typedef struct ap_lut {
    float rgb[2][AP_LUT_N][AP_LUT_N][3]; /* [base, flush][melanin][blood] */
    float lm0, lm1, lb0, lb1;
} ap_lut;

/* Oxygen saturation of flushed skin: erythema is extra arterial (oxygenated) blood, whose
 * low red absorption is what makes a flush red rather than dark. */
#define AP_FLUSH_OX 0.97f

static void ap_lut_build(ap_lut *L, float melanin, float eu, float ox)
{
    L->lm0 = logf(AP_LUT_MMIN);
    L->lm1 = logf(AP_LUT_MMAX);
    L->lb0 = logf(AP_LUT_BMIN);
    L->lb1 = logf(AP_LUT_BMAX);
    for (int i = 0; i < AP_LUT_N; i++) {
        float m = melanin * expf(L->lm0 + (L->lm1 - L->lm0) * (float)i / (AP_LUT_N - 1));
        if (m > 0.8f) m = 0.8f;
        for (int j = 0; j < AP_LUT_N; j++) {
            float b = expf(L->lb0 + (L->lb1 - L->lb0) * (float)j / (AP_LUT_N - 1));
            ap_skin_albedo(m, eu, b, ox, L->rgb[0][i][j]);
            ap_skin_albedo(m, eu, b, AP_FLUSH_OX > ox ? AP_FLUSH_OX : ox, L->rgb[1][i][j]);
        }
    }
}

/* flush in [0,1] blends towards the oxygenated table */
static void ap_lut_get(const ap_lut *L, float mmul, float blood, float flush, float rgb[3])
{
    float x = (logf(ap_clampf(mmul, AP_LUT_MMIN, AP_LUT_MMAX)) - L->lm0) / (L->lm1 - L->lm0) * (AP_LUT_N - 1);
    float y = (logf(ap_clampf(blood, AP_LUT_BMIN, AP_LUT_BMAX)) - L->lb0) / (L->lb1 - L->lb0) * (AP_LUT_N - 1);
    int i = (int)x, j = (int)y;
    if (i > AP_LUT_N - 2) i = AP_LUT_N - 2;
    if (j > AP_LUT_N - 2) j = AP_LUT_N - 2;
    float fx = x - (float)i, fy = y - (float)j;
    for (int c = 0; c < 3; c++) {
        float v[2];
        for (int t = 0; t < 2; t++) {
            float a = L->rgb[t][i][j][c] + (L->rgb[t][i + 1][j][c] - L->rgb[t][i][j][c]) * fx;
            float b = L->rgb[t][i][j + 1][c] + (L->rgb[t][i + 1][j + 1][c] - L->rgb[t][i][j + 1][c]) * fx;
            v[t] = a + (b - a) * fy;
        }
        rgb[c] = v[0] + (v[1] - v[0]) * flush;
    }
}

/* ---- images ---------------------------------------------------------------------------- */

static int ap_image_alloc(ap_image *im, int w, int h, int ch)
{
    im->w = w;
    im->h = h;
    im->channels = ch;
    im->data = malloc(sizeof(float) * (size_t)w * (size_t)h * (size_t)ch);
    return im->data ? 0 : -1;
}

void ap_maps_free(ap_maps *m)
{
    if (!m) return;
    for (int t = 0; t < AP_N_TILES; t++) {
        free(m->albedo[t].data);
        free(m->normal[t].data);
        free(m->roughness[t].data);
    }
    memset(m, 0, sizeof *m);
}

/* ---- skin ------------------------------------------------------------------------------ */

typedef struct ap_mole {
    float p[3], r;
} ap_mole;

typedef struct ap_ctx {
    const ap_params *P;
    const ap_anchors *A;
    uint32_t seed;
    ap_lut lut;
    float age_t, wrinkle;
    ap_mole moles[16];
    int nmoles;
} ap_ctx;

static float ap_seg_dist(const float p[3], const float a[3], const float b[3])
{
    float ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    float t = (ab[0] * ap[0] + ab[1] * ap[1] + ab[2] * ap[2]) / (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2] + 1e-12f);
    t = ap_clampf(t, 0, 1);
    float d[3] = {ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]};
    return sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* The sample-independent part of a skin texel: where it is relative to the anatomy (masks
 * in [0,1]) and the shapes of the wrinkles (depth patterns in [0,1], scaled per sample by age
 * and `wrinkles`). Computed once per model in ap_surface_raster. */
void ap_geom_texel(const ap_anchors *A, const ap_texel *tx, int has_lips, int has_beard, ap_geom *g)
{
    ap_noise_init();
    const float *p = tx->p;
    int lab = tx->label;
    memset(g, 0, sizeof *g);
    int lips = lab == SP_LABEL_LIP_UPPER || lab == SP_LABEL_LIP_LOWER;
    g->ear = lab == SP_LABEL_EAR_LEFT || lab == SP_LABEL_EAR_RIGHT;
    int lid = lab == SP_LABEL_EYELID_LEFT || lab == SP_LABEL_EYELID_RIGHT;
    g->cheek = fmaxf(ap_g(p, A->cheek[0], 0.028f), ap_g(p, A->cheek[1], 0.028f));
    g->nose = ap_g(p, A->nose_tip, 0.02f);
    if (lab == SP_LABEL_NOSE) g->nose = fmaxf(g->nose, 0.6f);
    g->chin = ap_g(p, A->chin, 0.022f);
    for (int e = 0; e < 2; e++) {
        float c[3] = {A->eye[e][0], A->eye[e][1] - 0.012f, A->eye[e][2] + 0.010f};
        g->eyering = fmaxf(g->eyering, ap_g(p, c, 0.014f));
    }
    if (lid) g->eyering = fmaxf(g->eyering, 0.7f);
    g->fore = ap_g(p, A->forehead, 0.04f);
    g->beard = (tx->region & AP_REGION_BEARD) ? 1.0f : 0.0f;
    if (!has_lips) { /* an ellipse about the lip centre, spanning the mouth corners */
        float hw = 0.5f * fabsf(A->mouth_corner[1][0] - A->mouth_corner[0][0]) + 0.002f;
        float lx = (p[0] - A->lip_centre[0]) / hw, ly = (p[1] - A->lip_centre[1]) / 0.0105f;
        if (lx * lx + ly * ly < 1.0f && p[2] > A->lip_centre[2] - 0.02f) lips = 1;
    }
    if (!has_beard && !lips) {
        /* upper lip below the nose; elsewhere below a line rising from the mouth corners to
         * the sideburns; above the throat */
        float ax = fabsf(p[0] - A->nose_tip[0]);
        float mx = 0.5f * fabsf(A->mouth_corner[1][0] - A->mouth_corner[0][0]);
        float y_mouth = A->mouth_corner[0][1] + 0.008f, y_side = A->eye[0][1] - 0.035f;
        float side_x = fabsf(A->eye[0][0] - A->nose_tip[0]) + 0.035f;
        float t = ap_clampf((ax - mx) / (side_x - mx), 0, 1);
        float top = ax < mx ? A->nose_tip[1] - 0.012f : y_mouth + (y_side - y_mouth) * t;
        float bot = A->chin[1] - 0.035f;
        g->beard = ap_smooth(top + 0.004f, top - 0.006f, p[1]) * ap_smooth(bot - 0.012f, bot, p[1]);
        if (p[2] < A->eye[0][2] - 0.07f) g->beard = 0;
    }
    g->lips = (uint8_t)lips;
    /* forehead lines: horizontal, wavy */
    float fl = ap_expn(-((p[0] - A->forehead[0]) * (p[0] - A->forehead[0])) / (0.045f * 0.045f) -
                       ((p[1] - A->forehead[1]) * (p[1] - A->forehead[1])) / (0.022f * 0.022f));
    if (fl > 0.01f) {
        float wave = ap_noise(p[0] / 0.02f, 0.0f, p[2] / 0.02f, 61u);
        float l = cosf(6.2831853f * (p[1] - A->forehead[1]) / 0.009f + 3.0f * wave);
        float l2 = fmaxf(0.0f, l) * fmaxf(0.0f, l);
        g->wfore = fl * l2 * l2 * l2;
    }
    /* crow's feet: radial lines fanning from the outer eye corners */
    for (int e = 0; e < 2; e++) {
        float dx = p[0] - A->eye_outer[e][0], dy = p[1] - A->eye_outer[e][1];
        float side = A->eye_outer[e][0] > A->nose_tip[0] ? 1.0f : -1.0f;
        if (dx * side < -0.002f) continue;
        float r = sqrtf(dx * dx + dy * dy);
        if (r > 0.024f) continue;
        float ang = atan2f(dy, fabsf(dx));
        float l = cosf(ang * 16.0f + 2.0f * ap_noise(r / 0.004f, (float)e, 0.0f, 67u));
        float fall = ap_smooth(0.002f, 0.006f, r) * (1.0f - ap_smooth(0.012f, 0.024f, r));
        float l2 = fmaxf(0.0f, l) * fmaxf(0.0f, l);
        l2 *= l2;
        g->wcrow = fmaxf(g->wcrow, fall * l2 * l2);
    }
    /* nasolabial folds, from the nose wings to beside the mouth corners */
    for (int e = 0; e < 2; e++) {
        float s = A->mouth_corner[e][0] > A->nose_tip[0] ? 1.0f : -1.0f;
        float alar[3] = {A->nose_tip[0] + s * 0.017f, A->nose_tip[1] + 0.004f, A->nose_tip[2] - 0.016f};
        float mc[3] = {A->mouth_corner[e][0] + s * 0.008f, A->mouth_corner[e][1] - 0.004f, A->mouth_corner[e][2]};
        float d = ap_seg_dist(p, alar, mc);
        g->wnaso = fmaxf(g->wnaso, ap_expn(-(d * d) / (0.0035f * 0.0035f)));
    }
}

/* One skin texel: albedo, height (m), roughness. */
static void ap_skin_texel(const ap_ctx *C, const ap_texel *tx, const ap_geom *g, float rgb[3], float *height, float *rough)
{
    const ap_params *P = C->P;
    const float *p = tx->p;
    int lips = g->lips;
    float cheek = g->cheek, nose = g->nose, chin = g->chin, eyering = g->eyering, fore = g->fore, beard = g->beard;
    float tzone = fmaxf(fmaxf(fore, nose), chin);

    /* chromophore modulation */
    float nb = ap_fbm(p, 0.025f, 2, C->seed + 11u);
    float nr = ap_fbm(p, 0.018f, 2, C->seed + 23u);
    float mmul = 1.0f + P->blotches * 0.35f * nb + P->eye_darkening * 0.55f * eyering;
    float blood = P->blood * (1.0f + P->redness * (1.8f * cheek + 1.5f * nose + 1.2f * (float)g->ear + 0.5f * chin));
    blood *= 1.0f + P->blotches * 0.6f * nr;
    blood *= 1.0f + 0.4f * P->eye_darkening * eyering;
    if (lips) {
        blood *= 1.8f + 2.5f * P->lip_redness;
        mmul *= P->melanin > 0.15f ? 1.15f : 0.75f;
    }
    if (P->freckles > 0.0f) {
        float fm = ap_clampf(1.3f * cheek + nose + 0.6f * fore, 0, 1);
        if (fm > 0.02f) mmul *= 1.0f + 2.0f * ap_spots(p, 0.0035f, 0.8f * P->freckles * fm, 0.25f, 0.5f, C->seed + 31u);
    }
    /* solar lentigines: from the mid forties, on forehead, cheeks and temples */
    float spots_density = ap_clampf((C->age_t - 0.35f) * 0.35f, 0, 0.25f);
    if (spots_density > 0.0f) {
        float sm = ap_clampf(fore + cheek, 0, 1);
        if (sm > 0.05f) mmul *= 1.0f + 0.9f * ap_spots(p, 0.012f, spots_density * sm, 0.15f, 0.4f, C->seed + 37u);
    }
    for (int k = 0; k < C->nmoles; k++) {
        const ap_mole *m = &C->moles[k];
        float d2 = (p[0] - m->p[0]) * (p[0] - m->p[0]) + (p[1] - m->p[1]) * (p[1] - m->p[1]) + (p[2] - m->p[2]) * (p[2] - m->p[2]);
        if (d2 < m->r * m->r * 2.0f) mmul *= 1.0f + 5.0f * (1.0f - ap_smooth(0.6f * m->r, m->r, sqrtf(d2)));
    }
    float flush = ap_clampf(0.5f * (blood / P->blood - 1.0f), 0, 1);
    ap_lut_get(&C->lut, mmul, blood, flush, rgb);

    /* hair in the skin and age; the pore field doubles as the stubble density */
    float pn = ap_noise(p[0] / 0.0007f, p[1] / 0.0007f, p[2] / 0.0007f, C->seed + 53u);
    float nh = 1.0f - pn;
    if (beard > 0.0f && P->stubble > 0.0f) {
        float s = beard * P->stubble * (0.22f + 0.16f * nh);
        rgb[0] *= 1.0f - s * 0.95f;
        rgb[1] *= 1.0f - s * 0.93f;
        rgb[2] *= 1.0f - s * 0.88f; /* slightly blue-grey shadow */
    }
    rgb[1] *= 1.0f - 0.03f * C->age_t;
    rgb[2] *= 1.0f - 0.08f * C->age_t;

    /* height field */
    float pore_w = P->pores * (0.4f + 0.8f * ap_clampf(nose + cheek, 0, 1)) * (lips ? 0.1f : 1.0f);
    float h = -2e-5f * pore_w * ap_smooth(0.55f, 0.85f, pn);
    float fw = ap_noise(p[0] / 0.004f, p[1] / 0.0009f, p[2] / 0.004f, C->seed + 59u);
    h += 1e-5f * (0.3f + C->wrinkle) * (fw - 0.5f);
    float wr = C->wrinkle;
    h -= wr * (1.2e-4f * g->wfore + 1.0e-4f * g->wcrow) + 4e-4f * ap_clampf(wr, 0, 1) * C->age_t * g->wnaso;
    *height = h;
    /* Roughness of the main specular lobe (the renderer adds the broad one, sc_head.c), from
     * measurements: Weyrich et al. 2006 fit Torrance-Sparrow lobes with slope width m ~0.3-0.45
     * over the face, the oily T-zone (forehead, nose, chin) sharpest and the dry cheeks broadest;
     * d'Eon & Luebke 2007 use m ~0.3-0.35. Taken as GGX alpha = roughness^2: the person's base
     * alpha (P->roughness in [0.38, 0.62] around 0.5 -> alpha [0.31, 0.37]) is lowered up to
     * 25% by oiliness on the T-zone, raised 12% on the cheeks, and lips, moist but not wet,
     * get alpha ~0.2 (the wet mouth and tear film are their own materials). */
    float alpha = 0.34f + 0.25f * (P->roughness - 0.5f);
    alpha *= (1.0f - 0.25f * P->oiliness * tzone) * (1.0f + 0.12f * cheek);
    if (lips) alpha = 0.6f * alpha;
    alpha *= 1.0f + 0.12f * P->pores * (pn - 0.5f);
    alpha *= 1.0f + 0.25f * P->stubble * beard;
    *rough = ap_clampf(sqrtf(alpha), 0.05f, 1.0f);
}

/* Phase 1 of a skin tile, rows [j0, j1): albedo, roughness and the height field. */
static void ap_skin_band(const ap_ctx *C, const ap_rtile *rt, ap_image *alb, ap_image *rgh, float *hf, int j0, int j1)
{
    int W = rt->w;
    float mean[3];
    ap_lut_get(&C->lut, 1.0f, C->P->blood, 0.0f, mean);
    for (int j = j0; j < j1; j++)
        for (int i = 0; i < W; i++) {
            size_t k = (size_t)j * (size_t)W + (size_t)i;
            const ap_texel *tx = &rt->tex[k];
            float rgb[3] = {mean[0], mean[1], mean[2]}, h = 0, r = sqrtf(0.34f + 0.25f * (C->P->roughness - 0.5f));
            if (tx->cov) ap_skin_texel(C, tx, &rt->geom[k], rgb, &h, &r);
            memcpy(&alb->data[3 * k], rgb, sizeof rgb);
            hf[k] = h;
            rgh->data[k] = r;
        }
}

/* Phase 2, rows [j0, j1): tangent-space normals from the finished height field. */
static void ap_normal_band(const ap_rtile *rt, const float *hf, ap_image *nrm, int j0, int j1)
{
    int W = rt->w, H = rt->h;
    float inv = 1.0f / (2.0f * rt->texel_m);
    for (int j = j0; j < j1; j++)
        for (int i = 0; i < W; i++) {
            size_t k = (size_t)j * (size_t)W + (size_t)i;
            int i0 = i > 0 ? i - 1 : i, i1 = i < W - 1 ? i + 1 : i, ja = j > 0 ? j - 1 : j, jb = j < H - 1 ? j + 1 : j;
            float dx = (hf[(size_t)j * (size_t)W + (size_t)i1] - hf[(size_t)j * (size_t)W + (size_t)i0]) * inv;
            float dy = (hf[(size_t)jb * (size_t)W + (size_t)i] - hf[(size_t)ja * (size_t)W + (size_t)i]) * inv;
            if (!rt->tex[k].cov) dx = dy = 0;
            float n[3] = {-dx, -dy, 1.0f}, l = sqrtf(n[0] * n[0] + n[1] * n[1] + 1.0f);
            for (int c = 0; c < 3; c++) nrm->data[3 * k + (size_t)c] = 0.5f + 0.5f * n[c] / l;
        }
}

/* ---- eyes ------------------------------------------------------------------------------ */

typedef struct ap_iris_pal {
    float inner[3], outer[3], fibre[3];
} ap_iris_pal;

static const ap_iris_pal k_iris[AP_IRIS_COUNT] = {
    {{0.16f, 0.075f, 0.030f}, {0.10f, 0.050f, 0.022f}, {0.22f, 0.12f, 0.05f}},   /* brown */
    {{0.060f, 0.030f, 0.015f}, {0.040f, 0.022f, 0.012f}, {0.09f, 0.05f, 0.025f}}, /* dark brown */
    {{0.20f, 0.11f, 0.030f}, {0.11f, 0.13f, 0.060f}, {0.25f, 0.20f, 0.08f}},     /* hazel */
    {{0.38f, 0.22f, 0.050f}, {0.30f, 0.17f, 0.040f}, {0.45f, 0.28f, 0.08f}},     /* amber */
    {{0.22f, 0.17f, 0.050f}, {0.08f, 0.15f, 0.070f}, {0.16f, 0.24f, 0.12f}},     /* green */
    {{0.16f, 0.20f, 0.240f}, {0.10f, 0.17f, 0.280f}, {0.32f, 0.40f, 0.48f}},     /* blue */
    {{0.22f, 0.22f, 0.210f}, {0.17f, 0.19f, 0.210f}, {0.36f, 0.38f, 0.40f}}};    /* grey */

#define AP_PUPIL_FRAC 0.38f /* rest pupil radius / iris radius */

/* Colour at normalised radius r (0 centre, 1 limbus, >1 sclera) and unit direction (cx, cy)
 * around the axis; v3 is a 3D point for the scleral vessels (unit sphere). */
static void ap_eye_color(const ap_params *P, uint32_t seed, float r, float cx, float cy, const float v3[3],
                         float bright, float rgb[3])
{
    const ap_iris_pal *pal = &k_iris[P->iris];
    float age_t = ap_clampf((P->age - 25.0f) / 55.0f, 0, 1);
    float scl[3] = {0.70f, 0.66f * (1.0f - 0.04f * age_t), 0.60f * (1.0f - 0.12f * age_t)};
    /* scleral vessels: thin ridges of noise, denser away from the iris and towards the corners
     * (none within 1.15 iris radii, so the noise is only evaluated outside) */
    float periph = ap_smooth(1.15f, 2.2f, r) * (0.4f + 0.6f * cx * cx);
    if (periph > 0.0f) {
        float ridge = 1.0f - fabsf(2.0f * ap_noise(v3[0] * 9.0f, v3[1] * 9.0f, v3[2] * 9.0f, seed + 71u) - 1.0f);
        float ridge2 = 1.0f - fabsf(2.0f * ap_noise(v3[0] * 23.0f, v3[1] * 23.0f, v3[2] * 23.0f, seed + 73u) - 1.0f);
        float ves = ap_clampf((0.35f + P->sclera_redness) * periph * (ap_smooth(0.90f, 0.98f, ridge) + 0.6f * ap_smooth(0.93f, 0.99f, ridge2)), 0, 0.9f);
        float vcol[3] = {0.50f, 0.10f, 0.08f};
        for (int c = 0; c < 3; c++) scl[c] = scl[c] * (1.0f - ves) + vcol[c] * ves;
    }
    if (r >= 1.06f) { memcpy(rgb, scl, sizeof scl); return; }
    if (r < AP_PUPIL_FRAC) { rgb[0] = rgb[1] = rgb[2] = 0.008f; return; }
    float t = (r - AP_PUPIL_FRAC) / (1.0f - AP_PUPIL_FRAC);
    float fib = ap_noise(cx * 38.0f, cy * 38.0f, t * 2.5f, seed + 79u);
    float fib2 = ap_noise(cx * 90.0f, cy * 90.0f, t * 6.0f, seed + 83u);
    float cry = ap_noise(cx * 11.0f, cy * 11.0f, t * 4.0f + 10.0f, seed + 89u);
    float tc = 0.30f + 0.06f * (ap_noise(cx * 5.0f, cy * 5.0f, 3.0f, seed + 97u) - 0.5f);
    float mixo = ap_smooth(tc - 0.06f, tc + 0.06f, t);
    float col[3];
    for (int c = 0; c < 3; c++) {
        col[c] = pal->inner[c] * (1.0f - mixo) + pal->outer[c] * mixo;
        col[c] *= (0.70f + 0.6f * fib) * bright;
        col[c] = col[c] * (1.0f - 0.35f * fib2) + pal->fibre[c] * bright * 0.35f * fib2;
    }
    float crypt = ap_smooth(0.70f, 0.80f, cry) * ap_smooth(0.2f, 0.3f, t) * (1.0f - ap_smooth(0.7f, 0.85f, t));
    float ring = ap_expn(-((t - tc) / 0.035f) * ((t - tc) / 0.035f));
    float ruff = 1.0f - ap_smooth(0.0f, 0.05f, t);
    float limb = ap_smooth(0.82f, 1.0f, t);
    for (int c = 0; c < 3; c++) {
        col[c] *= 1.0f - 0.55f * crypt;
        col[c] *= 1.0f + 0.30f * ring;
        col[c] = col[c] * (1.0f - 0.6f * ruff) + 0.03f * ruff * pal->inner[c] / (pal->inner[1] + 1e-3f);
        col[c] *= 1.0f - 0.65f * limb;
    }
    if (r > 1.0f) { /* blend into the sclera over the limbus */
        float s = ap_smooth(1.0f, 1.06f, r);
        for (int c = 0; c < 3; c++) col[c] = col[c] * (1.0f - s) + scl[c] * s;
    }
    memcpy(rgb, col, sizeof col);
}

static float ap_iris_brightness(uint32_t seed) { return 0.85f + 0.3f * ap_u01(ap_h32(seed ^ 0x1234567u)); }

static void ap_eye_band(const ap_params *P, uint32_t seed, const ap_raster *R, ap_image *alb, int j0, int j1)
{
    const ap_rtile *rt = &R->tile[AP_TILE_EYE];
    float ia = R->anchors.iris_angle > 0 ? R->anchors.iris_angle : 0.44f, br = ap_iris_brightness(seed);
    for (int k = j0 * rt->w; k < j1 * rt->w; k++) {
        const ap_texel *tx = &rt->tex[k];
        float rgb[3] = {0.008f, 0.008f, 0.008f}; /* empty texels: the pupil's hole in ICT's UVs */
        if (tx->cov) {
            float l = sqrtf(tx->p[0] * tx->p[0] + tx->p[1] * tx->p[1] + tx->p[2] * tx->p[2]) + 1e-9f;
            float v[3] = {tx->p[0] / l, tx->p[1] / l, tx->p[2] / l};
            float th = acosf(ap_clampf(v[2], -1, 1));
            float s = sqrtf(v[0] * v[0] + v[1] * v[1]) + 1e-9f;
            ap_eye_color(P, seed, th / ia, v[0] / s, v[1] / s, v, br, rgb);
        }
        memcpy(&alb->data[3 * k], rgb, sizeof rgb);
    }
}

int ap_iris_image(const ap_params *p, uint64_t seed, int w, ap_image *out, sp_err *err)
{
    memset(out, 0, sizeof *out);
    if (ap_params_check(p, err)) return -1;
    if (w < 8 || w > 4096) return sp_err_set(err, "appearance: iris image size %d outside [8, 4096]", w);
    if (ap_image_alloc(out, w, w, 3)) return sp_err_set(err, "appearance: out of memory");
    ap_noise_init();
    uint32_t s = (uint32_t)(sp_hash2(seed, sp_hash_str("eyes")) >> 32);
    float br = ap_iris_brightness(s);
    for (int j = 0; j < w; j++)
        for (int i = 0; i < w; i++) {
            float x = (2.0f * ((float)i + 0.5f) / (float)w - 1.0f), y = (2.0f * ((float)j + 0.5f) / (float)w - 1.0f);
            float r = sqrtf(x * x + y * y) * 1.25f, s2 = sqrtf(x * x + y * y) + 1e-9f;
            /* a point on the unit sphere at angle r * 0.55 rad from +z, for the vessel noise */
            float th = r * 0.55f, v[3] = {sinf(th) * x / s2, sinf(th) * y / s2, cosf(th)};
            float rgb[3];
            ap_eye_color(p, s, r, x / s2, y / s2, v, br, rgb);
            memcpy(&out->data[3 * ((size_t)j * (size_t)w + (size_t)i)], rgb, sizeof rgb);
        }
    return 0;
}

/* ---- teeth ----------------------------------------------------------------------------- */

/* Position-in-arch weights (0 = third molar ... 7 = central incisor). Third molars are the
 * teeth most often absent (agenesis and extraction), then first molars; canines least. */
static const float k_tooth_w[8] = {4.0f, 1.2f, 1.5f, 0.9f, 0.7f, 0.25f, 0.6f, 0.4f};

static int ap_tooth_pos(int k)
{
    int j = k % 16;
    return j < 8 ? j : 15 - j;
}

float ap_tooth_missing_weight(int k)
{
    if (k < 0 || k >= AP_N_TEETH) return 0.0f;
    float s = 0;
    for (int i = 0; i < 8; i++) s += k_tooth_w[i];
    return k_tooth_w[ap_tooth_pos(k)] * 8.0f / s;
}

int ap_teeth_missing(float prob, uint64_t seed, uint8_t missing[AP_N_TEETH])
{
    memset(missing, 0, AP_N_TEETH);
    if (!(prob >= 0.0f && prob <= 1.0f)) return -1;
    int n = 0;
    for (int k = 0; k < AP_N_TEETH; k++) {
        float pk = prob * ap_tooth_missing_weight(k);
        if (pk > 1.0f) pk = 1.0f;
        sp_rng r = sp_rng_make(seed, sp_hash2(sp_hash_str("tooth_missing"), (uint64_t)k));
        if (sp_rng_f01(&r) < pk) { missing[k] = 1; n++; }
    }
    return n;
}

static void ap_teeth_params(const ap_params *P, uint64_t seed, ap_maps *M, float cav_c[AP_N_TEETH][3],
                            float cav_r[AP_N_TEETH], const ap_raster *R)
{
    uint8_t miss[AP_N_TEETH];
    if (P->teeth_missing_given)
        for (int k = 0; k < AP_N_TEETH; k++) miss[k] = P->teeth_missing_which[k] != 0;
    else
        ap_teeth_missing(P->teeth_missing, sp_hash2(seed, 0x7eef), miss);
    for (int k = 0; k < AP_N_TEETH; k++) {
        sp_rng r = sp_rng_make(seed, sp_hash2(sp_hash_str("tooth"), (uint64_t)k));
        ap_tooth *t = &M->teeth[k];
        float shade = ap_clampf(P->teeth_shade + 0.12f * (sp_rng_f01(&r) - 0.5f), 0, 1);
        float bright[3] = {0.80f, 0.76f, 0.66f}, dark[3] = {0.60f, 0.52f, 0.38f};
        float y = P->teeth_yellowing * (0.85f + 0.3f * sp_rng_f01(&r));
        int pos = ap_tooth_pos(k);
        for (int c = 0; c < 3; c++) t->albedo[c] = bright[c] * (1 - shade) + dark[c] * shade;
        t->albedo[1] *= 1.0f - 0.07f * y;
        t->albedo[2] *= 1.0f - 0.28f * y;
        if (pos == 5) { t->albedo[1] *= 0.97f; t->albedo[2] *= 0.92f; } /* canines are more chromatic */
        t->edge_tint[0] = 0.55f;
        t->edge_tint[1] = 0.60f;
        t->edge_tint[2] = 0.68f;
        t->translucency = ap_clampf(0.15f + 0.85f * P->teeth_erosion * (pos >= 5 ? 1.0f : 0.3f), 0, 1);
        t->roughness = 0.25f + 0.15f * P->teeth_staining;
        t->cavity = sp_rng_f01(&r) < P->teeth_cavities;
        t->missing = miss[k];
        for (int c = 0; c < 3; c++)
            cav_c[k][c] = R->tooth_min[k][c] + (R->tooth_max[k][c] - R->tooth_min[k][c]) * (0.3f + 0.4f * sp_rng_f01(&r));
        cav_r[k] = 0.0006f + 0.001f * sp_rng_f01(&r);
    }
}

static void ap_teeth_band(const ap_params *P, uint32_t seed, const ap_raster *R, ap_maps *M,
                          const float cav_c[AP_N_TEETH][3], const float cav_r[AP_N_TEETH], int j0, int j1)
{
    const ap_rtile *rt = &R->tile[AP_TILE_TEETH];
    ap_image *alb = &M->albedo[AP_TILE_TEETH], *rgh = &M->roughness[AP_TILE_TEETH];
    for (int k = j0 * rt->w; k < j1 * rt->w; k++) {
        const ap_texel *tx = &rt->tex[k];
        int tooth = tx->kind - AP_KIND_TOOTH0;
        float rgb[3] = {0.75f, 0.70f, 0.6f}, rough = 0.3f;
        if (tx->cov && tooth >= 0 && tooth < AP_N_TEETH) {
            const ap_tooth *t = &M->teeth[tooth];
            const float *mn = R->tooth_min[tooth], *mx = R->tooth_max[tooth];
            float hy = (tx->p[1] - mn[1]) / (mx[1] - mn[1] + 1e-9f);
            float e = tooth < 16 ? hy : 1.0f - hy; /* 0 at the biting edge, 1 at the gum line */
            float hx = (tx->p[0] - mn[0]) / (mx[0] - mn[0] + 1e-9f);
            int pos = ap_tooth_pos(tooth);
            memcpy(rgb, t->albedo, sizeof rgb);
            float cerv = ap_smooth(0.55f, 1.0f, e); /* dentin shows through near the gum */
            rgb[1] *= 1.0f - 0.05f * cerv;
            rgb[2] *= 1.0f - 0.18f * cerv;
            float n = ap_noise(tx->p[0] / 0.0015f, tx->p[1] / 0.0015f, tx->p[2] / 0.0015f, seed + 101u);
            for (int c = 0; c < 3; c++) rgb[c] *= 0.95f + 0.1f * n;
            if (pos >= 5) { /* translucent, worn incisal edge of canines and incisors */
                float te = t->translucency * (1.0f - ap_smooth(0.0f, 0.35f, e));
                for (int c = 0; c < 3; c++) rgb[c] = rgb[c] * (1.0f - 0.7f * te) + 0.7f * te * t->edge_tint[c] * 0.6f;
            }
            if (P->teeth_staining > 0.0f) {
                float inter = 1.0f - ap_smooth(0.0f, 0.15f, fminf(hx, 1.0f - hx));
                float st = P->teeth_staining * ap_clampf(ap_smooth(0.75f, 1.0f, e) + 0.7f * inter, 0, 1) * (0.5f + n);
                st = ap_clampf(0.8f * st, 0, 0.85f);
                float sc[3] = {0.30f, 0.18f, 0.08f};
                for (int c = 0; c < 3; c++) rgb[c] = rgb[c] * (1.0f - st) + sc[c] * st;
                rough += 0.15f * st;
            }
            if (t->cavity) {
                float d = sqrtf((tx->p[0] - cav_c[tooth][0]) * (tx->p[0] - cav_c[tooth][0]) +
                                (tx->p[1] - cav_c[tooth][1]) * (tx->p[1] - cav_c[tooth][1]));
                float c2 = 1.0f - ap_smooth(0.6f * cav_r[tooth], cav_r[tooth], d);
                float cc[3] = {0.05f, 0.035f, 0.025f};
                for (int c = 0; c < 3; c++) rgb[c] = rgb[c] * (1.0f - c2) + cc[c] * c2;
                rough += 0.4f * c2;
            }
        }
        memcpy(&alb->data[3 * k], rgb, sizeof rgb);
        rgh->data[k] = rough;
    }
}

/* ---- gums and tongue ------------------------------------------------------------------- */

/* darker gums with more melanin (physiological gingival pigmentation) */
static void ap_mouth_colors(const ap_params *P, float gum[3], float tongue[3])
{
    float pig = ap_clampf((P->melanin - 0.08f) / 0.4f, 0, 1);
    gum[0] = 0.52f * (1 - 0.5f * pig);
    gum[1] = 0.17f * (1 - 0.55f * pig);
    gum[2] = 0.17f * (1 - 0.5f * pig);
    tongue[0] = 0.55f;
    tongue[1] = 0.20f;
    tongue[2] = 0.20f;
}

static void ap_mouth_band(const ap_params *P, uint32_t seed, const ap_raster *R, ap_maps *M, int j0, int j1)
{
    const ap_rtile *rt = &R->tile[AP_TILE_MOUTH];
    ap_image *alb = &M->albedo[AP_TILE_MOUTH], *rgh = &M->roughness[AP_TILE_MOUTH];
    float gum[3], tongue[3];
    ap_mouth_colors(P, gum, tongue);
    for (int k = j0 * rt->w; k < j1 * rt->w; k++) {
        const ap_texel *tx = &rt->tex[k];
        float n = ap_fbm(tx->p, 0.006f, 2, seed + 111u);
        float rgb[3], rough;
        if (tx->label == SP_LABEL_TONGUE) {
            float pap = ap_smooth(0.7f, 0.9f, ap_noise(tx->p[0] / 0.0008f, tx->p[1] / 0.0008f, tx->p[2] / 0.0008f, seed + 113u));
            for (int c = 0; c < 3; c++) rgb[c] = tongue[c] * (1.0f + 0.15f * n);
            float pc[3] = {0.70f, 0.42f, 0.40f};
            for (int c = 0; c < 3; c++) rgb[c] = rgb[c] * (1.0f - 0.4f * pap) + pc[c] * 0.4f * pap;
            rough = 0.45f + 0.2f * pap;
        } else {
            for (int c = 0; c < 3; c++) rgb[c] = gum[c] * (1.0f + 0.12f * n);
            rough = 0.3f;
        }
        memcpy(&alb->data[3 * k], rgb, sizeof rgb);
        rgh->data[k] = rough;
    }
}

/* ---- the whole set --------------------------------------------------------------------- */

/* (Re)allocates an image unless it already has this size (ap_generate reuses the buffers of
 * a previous result, which saves page faults in a dataset loop). */
static int ap_image_ensure(ap_image *im, int w, int h, int ch)
{
    if (im->data && im->w == w && im->h == h && im->channels == ch) return 0;
    free(im->data);
    im->data = NULL;
    return ap_image_alloc(im, w, h, ch);
}

static void ap_image_fill(ap_image *im, const float *v)
{
    for (int k = 0; k < im->w * im->h; k++)
        for (int c = 0; c < im->channels; c++) im->data[(size_t)k * (size_t)im->channels + (size_t)c] = v[c];
}

#define AP_BAND 16 /* rows per job */

typedef struct ap_job {
    int kind, tile, j0, j1; /* kind: 0 skin, 1 normals, 2 eye, 3 teeth, 4 mouth */
} ap_job;

typedef struct ap_run {
    const ap_params *P;
    const ap_raster *R;
    ap_ctx *C;
    ap_maps *M;
    float *hf[2];
    uint32_t eye_seed, teeth_seed, mouth_seed;
    float cav_c[AP_N_TEETH][3], cav_r[AP_N_TEETH];
    ap_job *jobs;
    int njobs;
    atomic_int next;
} ap_run;

static void ap_do_job(ap_run *X, const ap_job *jb)
{
    const ap_rtile *rt = &X->R->tile[jb->tile];
    switch (jb->kind) {
    case 0: ap_skin_band(X->C, rt, &X->M->albedo[jb->tile], &X->M->roughness[jb->tile], X->hf[jb->tile], jb->j0, jb->j1); break;
    case 1: ap_normal_band(rt, X->hf[jb->tile], &X->M->normal[jb->tile], jb->j0, jb->j1); break;
    case 2: ap_eye_band(X->P, X->eye_seed, X->R, &X->M->albedo[AP_TILE_EYE], jb->j0, jb->j1); break;
    case 3: ap_teeth_band(X->P, X->teeth_seed, X->R, X->M, (const float(*)[3])X->cav_c, X->cav_r, jb->j0, jb->j1); break;
    default: ap_mouth_band(X->P, X->mouth_seed, X->R, X->M, jb->j0, jb->j1); break;
    }
}

static void *ap_worker(void *arg)
{
    ap_run *X = arg;
    for (;;) {
        int k = atomic_fetch_add(&X->next, 1);
        if (k >= X->njobs) break;
        ap_do_job(X, &X->jobs[k]);
    }
    return NULL;
}

/* Runs jobs [first, first+n) on `threads` threads (the caller is one of them), as many as asked
 * (no cap). The maps do not depend on the thread count, so a thread that cannot be started
 * (or a failed allocation of the handles) only means the others take its jobs. */
static void ap_run_jobs(ap_run *X, ap_job *jobs, int n, int threads)
{
    X->jobs = jobs;
    X->njobs = n;
    atomic_store(&X->next, 0);
    pthread_t *th = threads > 1 ? malloc(sizeof *th * (size_t)(threads - 1)) : NULL;
    int nt = 0;
    for (int t = 1; th && t < threads; t++)
        if (pthread_create(&th[nt], NULL, ap_worker, X) == 0) nt++;
    ap_worker(X);
    for (int t = 0; t < nt; t++) pthread_join(th[t], NULL);
    free(th);
}

static int ap_add_bands(ap_job *jobs, int n, int kind, int tile, int h)
{
    for (int j = 0; j < h; j += AP_BAND) {
        ap_job jb = {kind, tile, j, j + AP_BAND < h ? j + AP_BAND : h};
        jobs[n++] = jb;
    }
    return n;
}

int ap_generate(const ap_params *p, uint64_t seed, const ap_raster *R, int threads, ap_maps *M, sp_err *err)
{
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (ap_params_check(p, err)) return -1;
    if (!R) return sp_err_set(err, "appearance: no raster");
    if (R->resolution != p->resolution)
        return sp_err_set(err, "appearance: raster made at resolution %d, parameters ask for %d", R->resolution, p->resolution);
    if (threads < 1) threads = 1;
    ap_noise_init();
    ap_run *X = calloc(1, sizeof *X);
    ap_ctx *C = malloc(sizeof *C);
    if (!X || !C) { free(X); free(C); return sp_err_set(err, "appearance: out of memory"); }
    C->P = p;
    C->A = &R->anchors;
    C->seed = (uint32_t)(sp_hash2(seed, sp_hash_str("skin")) >> 32);
    ap_lut_build(&C->lut, p->melanin, p->eumelanin, p->oxygenation);
    C->age_t = ap_clampf((p->age - 25.0f) / 55.0f, 0, 1);
    C->wrinkle = ap_clampf(0.9f * C->age_t + p->wrinkles, 0, 1.5f);
    /* moles: template positions of random face-skin texels */
    C->nmoles = 0;
    int want = (int)lrintf(p->moles * 12.0f);
    const ap_rtile *face = &R->tile[AP_TILE_FACE];
    sp_rng mr = sp_rng_make(seed, sp_hash_str("moles"));
    for (int tries = 0; C->nmoles < want && C->nmoles < 16 && tries < 2000; tries++) {
        uint32_t k = sp_rng_below(&mr, (uint32_t)(face->w * face->h));
        const ap_texel *tx = &face->tex[k];
        if (tx->cov != 2 || tx->label != SP_LABEL_SKIN) continue;
        ap_mole *m = &C->moles[C->nmoles++];
        memcpy(m->p, tx->p, sizeof m->p);
        m->r = 0.0008f + 0.0017f * sp_rng_f01(&mr) * sp_rng_f01(&mr);
    }

    int rc = 0;
    for (int t = 0; t < AP_N_TILES; t++) {
        const ap_rtile *rt = &R->tile[t];
        M->tile_u[t] = rt->tile_u;
        rc |= ap_image_ensure(&M->albedo[t], rt->w, rt->h, 3);
        rc |= ap_image_ensure(&M->normal[t], rt->w, rt->h, 3);
        rc |= ap_image_ensure(&M->roughness[t], rt->w, rt->h, 1);
    }
    for (int t = 0; t < 2; t++) {
        X->hf[t] = malloc(sizeof(float) * (size_t)R->tile[t].w * (size_t)R->tile[t].h);
        if (!X->hf[t]) rc = -1;
    }
    int maxjobs = 0;
    for (int t = 0; t < AP_N_TILES; t++) maxjobs += 2 * (R->tile[t].h / AP_BAND + 1);
    ap_job *jobs = malloc(sizeof *jobs * (size_t)maxjobs);
    if (!jobs) rc = -1;
    if (rc == 0) {
        X->P = p;
        X->R = R;
        X->C = C;
        X->M = M;
        X->eye_seed = (uint32_t)(sp_hash2(seed, sp_hash_str("eyes")) >> 32);
        X->teeth_seed = (uint32_t)(sp_hash2(seed, sp_hash_str("teeth_tex")) >> 32);
        X->mouth_seed = (uint32_t)(sp_hash2(seed, sp_hash_str("mouth")) >> 32);
        ap_teeth_params(p, sp_hash2(seed, sp_hash_str("teeth")), M, X->cav_c, X->cav_r, R);
        int n = 0;
        n = ap_add_bands(jobs, n, 0, AP_TILE_FACE, R->tile[AP_TILE_FACE].h);
        n = ap_add_bands(jobs, n, 0, AP_TILE_HEAD, R->tile[AP_TILE_HEAD].h);
        n = ap_add_bands(jobs, n, 2, AP_TILE_EYE, R->tile[AP_TILE_EYE].h);
        n = ap_add_bands(jobs, n, 3, AP_TILE_TEETH, R->tile[AP_TILE_TEETH].h);
        n = ap_add_bands(jobs, n, 4, AP_TILE_MOUTH, R->tile[AP_TILE_MOUTH].h);
        ap_run_jobs(X, jobs, n, threads);
        n = 0;
        n = ap_add_bands(jobs, n, 1, AP_TILE_FACE, R->tile[AP_TILE_FACE].h);
        n = ap_add_bands(jobs, n, 1, AP_TILE_HEAD, R->tile[AP_TILE_HEAD].h);
        ap_run_jobs(X, jobs, n, threads);
        static const float flat[3] = {0.5f, 0.5f, 1.0f}, wet = 0.1f;
        for (int t = AP_TILE_MOUTH; t < AP_N_TILES; t++) ap_image_fill(&M->normal[t], flat);
        ap_image_fill(&M->roughness[AP_TILE_EYE], &wet);
    }
    free(jobs);
    free(X->hf[0]);
    free(X->hf[1]);
    free(X);

    ap_lut_get(&C->lut, 1.0f, p->blood, 0.0f, M->skin_mean_albedo);
    M->skin_ita_deg = ap_ita_deg(M->skin_mean_albedo);
    M->skin_roughness = p->roughness;
    M->skin_specular = 1.0f;
    uint32_t es = (uint32_t)(sp_hash2(seed, sp_hash_str("eyes")) >> 32);
    float br = ap_iris_brightness(es);
    for (int c = 0; c < 3; c++) M->iris_color[c] = 0.5f * (k_iris[p->iris].inner[c] + k_iris[p->iris].outer[c]) * br;
    M->sclera_color[0] = 0.70f;
    M->sclera_color[1] = 0.66f;
    M->sclera_color[2] = 0.60f;
    M->iris_angle = R->anchors.iris_angle > 0 ? R->anchors.iris_angle : 0.44f;
    M->pupil_angle = AP_PUPIL_FRAC * M->iris_angle;
    ap_mouth_colors(p, M->gum_color, M->tongue_color);
    free(C);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    M->seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (rc) return sp_err_set(err, "appearance: out of memory");
    return 0;
}
