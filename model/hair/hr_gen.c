/* hr_gen: the procedural hair generator (see hr_gen.h).
 *
 * There is no public hairstyle data set to train a decoder on here, so H is procedural but
 * keeps the paper's interface: a named style plus a 16-d code becomes a scalp texture of
 * Legendre coefficients, and everything downstream (resizing, strand counts, evaluation at k
 * points, files) only sees the texture. A style is grown as 64^2 guide strands on the
 * template head: each guide leaves the scalp along a comb direction lifted by `volume`, bends
 * under gravity (stiffer when short), slides over a shell around the head (the obstacle map
 * of hr_scalp plus a volume offset), stops at a cut height (bobs) or at its length, and for
 * ponytails and buns first runs to a gather point. Guides are fitted to 18 coefficients and
 * the texture is resampled bilinearly to the final resolution (guide-hair interpolation).
 * The density channel is the hairline: a soft, piecewise-linear polar-angle limit around the
 * scalp (front, temples, sideburns, above the ears, nape), receding with `hairline`.
 *
 * Evaluation draws one candidate root per cell of a grid sized for the requested strand count
 * (jittered, kept with probability = density), reads the coefficients there, evaluates the
 * series in the posed root frame, then adds what a degree-5 series cannot hold: curl (a helix
 * about the strand), clumping (pull towards jittered clump guides), frizz, and finally pushes
 * every control point out of the posed head. All randomness is hashed from (seed, purpose,
 * cell), so a strand does not change when others are added. */
#include "hr_gen.h"
#include "hr_io.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sp_labels.h"
#include "sp_rng.h"

#define PI_F 3.14159265358979323846f
#define GUIDE_RES 64

/* ---------------------------------------------------------------- names */

static const char *const k_style_names[HR_STYLE_COUNT] = {
    "bald", "buzz", "short", "crew", "side_part", "bob", "shoulder", "long_straight", "long_wavy",
    "curly", "afro", "ponytail", "bun", "receding"};
static const char *const k_facial_names[HR_FACIAL_COUNT] = {"none", "stubble", "moustache", "goatee", "beard"};
static const char *const k_code_names[HR_CODE_DIM] = {
    "length", "volume", "gravity", "part", "hairline", "fringe_length", "side_length", "back_length",
    "wave_amplitude", "wave_frequency", "curl", "clumping", "frizz", "swirl", "root_lift", "density"};

const char *hr_style_name(int id) { return id >= 0 && id < HR_STYLE_COUNT ? k_style_names[id] : NULL; }
const char *hr_facial_name(int id) { return id >= 0 && id < HR_FACIAL_COUNT ? k_facial_names[id] : NULL; }
const char *hr_code_name(int d) { return d >= 0 && d < HR_CODE_DIM ? k_code_names[d] : NULL; }

int hr_style_find(const char *name)
{
    for (int i = 0; name && i < HR_STYLE_COUNT; i++)
        if (!strcmp(name, k_style_names[i])) return i;
    return -1;
}

int hr_facial_find(const char *name)
{
    for (int i = 0; name && i < HR_FACIAL_COUNT; i++)
        if (!strcmp(name, k_facial_names[i])) return i;
    return -1;
}

/* ---------------------------------------------------------------- presets */

enum comb { COMB_BACK, COMB_PART, COMB_FRINGE, COMB_PONY, COMB_BUN, COMB_OUT };

typedef struct preset {
    float len_top, len_front, len_side, len_back; /* metres */
    float cut_y;       /* metres (template y); strands stop below; -1 = none */
    int comb;
    float lift_deg;    /* root lift off the scalp */
    float wave_amp, wave_freq; /* in-series wave: metres, waves per strand */
    float recession;   /* added to the hairline knob */
    float crown_thin;  /* 0..1 thinning at the crown */
    /* defaults of the recipe knobs */
    float volume, gravity, curl, curl_turns, clump, frizz, part;
} preset;

static const preset k_presets[HR_STYLE_COUNT] = {
    /*            top    front  side   back   cut    comb         lift wamp   wfreq rec  crown vol  grav curl   turns clump frizz part */
    [HR_STYLE_BALD] = {0.001f, 0.001f, 0.001f, 0.001f, -1.f, COMB_BACK, 5, 0, 0, 0, 0, 0.0f, 0.0f, 0, 0, 0, 0, 0},
    [HR_STYLE_BUZZ] = {0.005f, 0.005f, 0.004f, 0.004f, -1.f, COMB_BACK, 25, 0, 0, 0, 0, 0.05f, 0.2f, 0, 0, 0.0f, 0.05f, 0},
    [HR_STYLE_SHORT] = {0.06f, 0.05f, 0.03f, 0.03f, -1.f, COMB_BACK, 10, 0, 0, 0, 0, 0.2f, 1.0f, 0, 0, 0.25f, 0.08f, 0},
    [HR_STYLE_CREW] = {0.03f, 0.035f, 0.012f, 0.012f, -1.f, COMB_BACK, 35, 0, 0, 0, 0, 0.3f, 0.4f, 0, 0, 0.15f, 0.1f, 0},
    [HR_STYLE_SIDE_PART] = {0.09f, 0.09f, 0.04f, 0.05f, -1.f, COMB_PART, 20, 0, 0, 0, 0, 0.3f, 0.8f, 0, 0, 0.3f, 0.08f, -0.4f},
    [HR_STYLE_BOB] = {0.22f, 0.05f, 0.2f, 0.2f, -0.035f, COMB_FRINGE, 15, 0, 0, 0, 0, 0.25f, 1.0f, 0, 0, 0.3f, 0.06f, 0},
    [HR_STYLE_SHOULDER] = {0.32f, 0.28f, 0.3f, 0.3f, -0.14f, COMB_PART, 15, 0.004f, 1.0f, 0, 0, 0.3f, 1.0f, 0, 0, 0.35f, 0.08f, -0.15f},
    [HR_STYLE_LONG_STRAIGHT] = {0.5f, 0.45f, 0.48f, 0.5f, -1.f, COMB_PART, 12, 0, 0, 0, 0, 0.25f, 1.0f, 0, 0, 0.3f, 0.05f, 0},
    [HR_STYLE_LONG_WAVY] = {0.48f, 0.42f, 0.45f, 0.48f, -1.f, COMB_PART, 18, 0.012f, 1.2f, 0, 0, 0.45f, 1.0f, 0.004f, 9.f, 0.45f, 0.12f, -0.2f},
    [HR_STYLE_CURLY] = {0.18f, 0.15f, 0.15f, 0.16f, -1.f, COMB_PART, 35, 0, 0, 0, 0, 0.7f, 0.7f, 0.006f, 35.f, 0.6f, 0.2f, 0},
    [HR_STYLE_AFRO] = {0.11f, 0.1f, 0.1f, 0.1f, -1.f, COMB_OUT, 80, 0, 0, 0, 0, 1.2f, 0.15f, 0.003f, 90.f, 0.3f, 0.35f, 0},
    [HR_STYLE_PONYTAIL] = {0.42f, 0.4f, 0.42f, 0.4f, -1.f, COMB_PONY, 8, 0, 0, 0, 0, 0.1f, 1.0f, 0, 0, 0.4f, 0.05f, 0},
    [HR_STYLE_BUN] = {0.36f, 0.34f, 0.36f, 0.34f, -1.f, COMB_BUN, 8, 0, 0, 0, 0, 0.1f, 0.3f, 0, 0, 0.3f, 0.05f, 0},
    [HR_STYLE_RECEDING] = {0.03f, 0.025f, 0.015f, 0.015f, -1.f, COMB_BACK, 30, 0, 0, 0.8f, 0.55f, 0.25f, 0.5f, 0, 0, 0.1f, 0.1f, 0},
};

void hr_params_default(hr_params *p, int style)
{
    memset(p, 0, sizeof *p);
    if (style < 0 || style >= HR_STYLE_COUNT) style = HR_STYLE_SHORT;
    const preset *s = &k_presets[style];
    p->style = style;
    p->length = 1.f;
    p->density = style == HR_STYLE_BALD ? 0.f : 1.f;
    p->strand_count = 0;
    p->points = 12;
    p->curl = s->curl;
    p->curl_turns_per_m = s->curl_turns > 0 ? s->curl_turns : 25.f;
    p->clumping = s->clump;
    p->frizz = s->frizz;
    p->part = s->part;
    p->hairline = 0.f;
    p->volume = s->volume;
    p->gravity = s->gravity;
    p->eumelanin = 1.3f;
    p->pheomelanin = 0.2f;
    p->grey = 0.f;
    p->radius_m = 40e-6f;
    p->facial = HR_FACIAL_NONE;
    p->facial_length = 0.f;
    p->facial_density = 1.f;
    p->brow_density = 1.f;
    p->brow_length = 0.009f;
    p->lash_length = 0.009f;
    p->seed = 1;
}

static float clampf(float x, float a, float b) { return x < a ? a : (x > b ? b : x); }
static float smooth01(float x) { x = clampf(x, 0.f, 1.f); return x * x * (3.f - 2.f * x); }
static float dot3(const float *a, const float *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static float norm3(float *a)
{
    float l = sqrtf(dot3(a, a));
    if (l > 0.f) for (int k = 0; k < 3; k++) a[k] /= l;
    return l;
}
static void cross3(const float *a, const float *b, float *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}
static float hash01(uint64_t a, uint64_t b, uint64_t c) { return (float)(sp_hash3(a, b, c) >> 40) * 0x1p-24f; }

/* Resolved style: preset + code + knobs. */
typedef struct resolved {
    preset s;
    float len_scale, volume, gravity, part, recession, lift, wave_amp, wave_freq, swirl, density;
} resolved;

static void resolve(const hr_params *p, resolved *r)
{
    r->s = k_presets[p->style >= 0 && p->style < HR_STYLE_COUNT ? p->style : HR_STYLE_SHORT];
    const float *c = p->code;
    r->len_scale = p->length * expf(0.25f * c[0]);
    r->volume = clampf(p->volume + 0.2f * c[1], 0.f, 1.5f);
    r->gravity = clampf(p->gravity + 0.2f * c[2], 0.f, 1.5f);
    r->part = clampf(p->part + 0.25f * c[3], -1.f, 1.f);
    r->recession = clampf(p->hairline + r->s.recession + 0.25f * c[4], -1.f, 1.5f);
    r->s.len_front *= expf(0.3f * c[5]);
    r->s.len_side *= expf(0.3f * c[6]);
    r->s.len_back *= expf(0.3f * c[7]);
    r->wave_amp = fmaxf(0.f, r->s.wave_amp + 0.004f * c[8]);
    r->wave_freq = clampf(r->s.wave_freq * expf(0.2f * c[9]), 0.f, 1.6f);
    r->swirl = 0.3f * c[13];
    r->lift = (r->s.lift_deg + 8.f * c[14] + 25.f * (r->volume - r->s.volume)) * PI_F / 180.f;
    r->density = clampf(p->density * (1.f + 0.1f * c[15]), 0.f, 1.f);
}

/* ---------------------------------------------------------------- hairline */

/* Polar angle limit (degrees from the scalp pole) as a function of the angle from the front
 * about the pole (0 front, 180 nape), measured on the ICT template: forehead, temples,
 * sideburn in front of the ear, above the ear, behind it, nape. */
static float hairline_theta(float from_front_deg, float recession)
{
    static const float a[] = {0, 30, 50, 64, 72, 79, 114, 126, 150, 180};
    static const float th[] = {71, 74, 80, 97, 99, 85, 85, 100, 119, 126};
    static const float rec[] = {9, 15, 16, 6, 0, 0, 0, 0, 0, 0};
    int n = (int)(sizeof a / sizeof *a);
    float x = clampf(from_front_deg, 0.f, 180.f);
    int i = 0;
    while (i < n - 2 && x > a[i + 1]) i++;
    float f = (x - a[i]) / (a[i + 1] - a[i]);
    float t = th[i] + f * (th[i + 1] - th[i]);
    float r = rec[i] + f * (rec[i + 1] - rec[i]);
    return t - recession * r;
}

static float density_at(float u, float v, float recession, float crown_thin)
{
    float x = 2.f * (u - 0.5f), y = -2.f * (v - 0.5f); /* y: + towards the front */
    float rho = sqrtf(x * x + y * y);
    if (rho >= 1.f) return 0.f;
    float theta = 2.f * asinf(rho * sinf(65.f * PI_F / 180.f)) * 180.f / PI_F;
    float from_front = rho > 1e-6f ? acosf(clampf(y / rho, -1.f, 1.f)) * 180.f / PI_F : 0.f;
    float lim = hairline_theta(from_front, recession);
    float d = smooth01((lim - theta + 1.5f) / 3.f);
    if (crown_thin > 0.f) {
        float cx = x, cy = y + 0.15f; /* the crown sits behind the disc centre */
        float cr = sqrtf(cx * cx + cy * cy);
        d *= 1.f - crown_thin * (1.f - smooth01((cr - 0.15f) / 0.2f));
    }
    return d;
}

/* ---------------------------------------------------------------- guide growth */

static void tangential(const float *v, const float *n, float *o)
{
    float d = dot3(v, n);
    for (int k = 0; k < 3; k++) o[k] = v[k] - d * n[k];
}

/* Grows one guide (100 points, metres, head frame) from root x0 with frame t, b, n. */
/* Guide length at scalp (u, v): region lengths - front (v small), back (v large), sides
 * (|u - 0.5| large) - and the fringe; *fw_out gets the fringe weight. */
static float guide_length(const resolved *r, float u, float v, uint64_t seed, float *fw_out)
{
    float fx = 2.f * (u - 0.5f), fy = 2.f * (v - 0.5f);
    float wf = smooth01((-fy - 0.25f) / 0.5f), wb = smooth01((fy - 0.1f) / 0.6f), ws = smooth01((fabsf(fx) - 0.35f) / 0.4f);
    float len = r->s.len_top;
    len += wf * (r->s.len_front - len);
    len += ws * (1.f - wf) * (r->s.len_side - len);
    len += wb * (r->s.len_back - len);
    /* fringe weight: bangs over the forehead; the length turns short before the comb turns
     * forward, so interpolated guides between bangs and side hair are short or sideways */
    float fw = r->s.comb == COMB_FRINGE ? smooth01((0.62f - fabsf(fx)) / 0.14f) * smooth01((-0.28f - fy) / 0.14f) : 0.f;
    len += smooth01(fw / 0.35f) * (r->s.len_front - len);
    len *= r->len_scale * (0.92f + 0.16f * hash01(seed, 11, (uint64_t)(u * 1e6f) * 7919u + (uint64_t)(v * 1e6f)));
    if (len < 0.0005f) len = 0.0005f;
    *fw_out = fw;
    return len;
}

/* Comb direction c at the root (not yet tangential), swirled about n; 1 for a fringe guide. */
static int guide_comb(const resolved *r, float v, const float *x0, const float *t, const float *n, float fw, float c[3])
{
    float fy = 2.f * (v - 0.5f), tmp[3];
    int fringe = 0;
    float xpart = 0.035f * r->part;
    for (int k = 0; k < 3; k++) c[k] = t[k];
    switch (r->s.comb) {
    case COMB_PART:
    case COMB_FRINGE: {
        float side = x0[0] > xpart ? 1.f : -1.f;
        float ex[3] = {side, 0.f, 0.f};
        tangential(ex, n, tmp);
        norm3(tmp);
        float wpart = 1.f - smooth01((fy - 0.2f) / 0.5f); /* the part fades towards the back */
        for (int k = 0; k < 3; k++) c[k] = wpart * tmp[k] + (1.f - wpart + 0.3f) * t[k];
        if (fw > 0.f) {
            float a = smooth01((fw - 0.4f) / 0.3f);
            norm3(c);
            for (int k = 0; k < 3; k++) c[k] = (1.f - a) * c[k] - a * t[k];
            fringe = fw > 0.5f;
        }
        break;
    }
    case COMB_PONY:
    case COMB_BUN: {
        float G[3] = {0.f, r->s.comb == COMB_PONY ? 0.062f : 0.112f, r->s.comb == COMB_PONY ? -0.097f : -0.078f};
        float d[3] = {G[0] - x0[0], G[1] - x0[1], G[2] - x0[2]};
        tangential(d, n, c);
        break;
    }
    case COMB_OUT:
        for (int k = 0; k < 3; k++) c[k] = t[k] * 0.2f + n[k];
        break;
    default:
        break;
    }
    if (r->swirl != 0.f) { /* rotate about n */
        float bn[3];
        cross3(n, c, bn);
        for (int k = 0; k < 3; k++) c[k] = c[k] * cosf(r->swirl) + bn[k] * sinf(r->swirl);
    }
    return fringe;
}

/* State of one guide while it grows. */
typedef struct guide_walk {
    float C[3];          /* head centre */
    float G[3];          /* ponytail / bun gather point */
    float e1[3], e2[3];  /* the bun's coil plane */
    float step, curv, shell, len;
    int phase2, fringe;  /* past the gather point; a fringe guide */
    float bun_ang, bun_r;
} guide_walk;

/* The growth direction d at step i from x: towards the gather point, then down the tail or
 * round the bun; outwards (afro); else bent by gravity. */
static void guide_steer(const resolved *r, guide_walk *W, const float x[3], int i, uint64_t seed, float d[3])
{
    const float *G = W->G, *C = W->C;
    float step = W->step;
    if (r->s.comb == COMB_PONY || r->s.comb == COMB_BUN) {
        float g[3] = {G[0] - x[0], G[1] - x[1], G[2] - x[2]};
        float dg = norm3(g);
        if (!W->phase2 && dg < 0.012f) {
            W->phase2 = 1;
            W->bun_ang = atan2f(x[1] - G[1], x[0] - G[0]);
            W->bun_r = 0.008f + 0.01f * hash01(seed, 12, (uint64_t)i);
        }
        if (!W->phase2) {
            for (int k = 0; k < 3; k++) d[k] += 0.25f * (g[k] - d[k]);
        } else if (r->s.comb == COMB_PONY) {
            float tail[3] = {0.f, -1.f, -0.12f};
            norm3(tail);
            for (int k = 0; k < 3; k++) d[k] += 0.3f * (tail[k] - d[k]);
        } else { /* bun: coil about G in the plane (e1, e2), growing outwards */
            W->bun_ang += step / fmaxf(W->bun_r, 0.005f);
            W->bun_r += step * 0.06f;
            float target[3];
            for (int k = 0; k < 3; k++)
                target[k] = G[k] + W->bun_r * (cosf(W->bun_ang) * W->e1[k] + sinf(W->bun_ang) * W->e2[k]) + 0.01f * (0.f) ;
            target[2] -= 0.012f * smooth01(W->bun_r / 0.03f);
            for (int k = 0; k < 3; k++) d[k] = target[k] - x[k];
            if (norm3(d) < 1e-9f) d[1] = -1.f;
        }
    } else if (r->s.comb == COMB_OUT) {
        float rad[3] = {x[0] - C[0], x[1] - C[1], x[2] - C[2]};
        norm3(rad);
        for (int k = 0; k < 3; k++) d[k] += 0.15f * (rad[k] - d[k]);
        d[1] -= W->curv * step;
    } else {
        d[1] -= W->curv * step;
    }
    norm3(d);
}

/* The next point xn slides over the shell around the head, and (not a fringe) stays out of a box
 * in front of the face (template metres); d follows. */
static void guide_collide(const hr_posed *tp, const guide_walk *W, float s, float xn[3], float d[3])
{
    const float *C = W->C;
    float rs = hr_posed_surface_radius(tp, xn);
    float rad[3] = {xn[0] - C[0], xn[1] - C[1], xn[2] - C[2]};
    float lr = norm3(rad);
    float want = rs + W->shell * smooth01(s * W->len / 0.03f) + 0.0005f;
    if (rs > 0.f && lr < want) {
        for (int k = 0; k < 3; k++) xn[k] = C[k] + rad[k] * want;
        float dr = dot3(d, rad);
        if (dr < 0.f) for (int k = 0; k < 3; k++) d[k] -= dr * rad[k];
        norm3(d);
    }
    if (!W->fringe && xn[2] > 0.01f && xn[1] < 0.085f && xn[1] > -0.13f && fabsf(xn[0]) < 0.072f) {
        float sx = xn[0] >= 0.f ? 1.f : -1.f;
        xn[0] = sx * 0.072f;
        if (d[0] * sx < 0.f) d[0] = 0.f;
        norm3(d);
    }
}

/* waves: a sine sideways to the strand, growing from the root */
static void guide_wave(const resolved *r, float u, float v, const float *n, uint64_t seed, float *pts)
{
    if (!(r->wave_amp > 0.f && r->wave_freq > 0.f)) return;
    float ph = 6.2832f * hash01(seed, 13, (uint64_t)(u * 4096) * 4099u + (uint64_t)(v * 4096));
    float side[3];
    float dd[3] = {pts[(HR_NPTS - 1) * 3] - pts[0], pts[(HR_NPTS - 1) * 3 + 1] - pts[1], pts[(HR_NPTS - 1) * 3 + 2] - pts[2]};
    cross3(dd, n, side);
    norm3(side);
    for (int j = 0; j < HR_NPTS; j++) {
        float s = (float)j / (HR_NPTS - 1);
        float a = r->wave_amp * smooth01(s * 4.f) * (sinf(ph + 6.2832f * r->wave_freq * s) - sinf(ph));
        for (int k = 0; k < 3; k++) pts[j * 3 + k] += a * side[k];
    }
}

static void grow_guide(const resolved *r, const hr_posed *tp, float u, float v, const float *x0, const float *t,
                       const float *b, const float *n, uint64_t seed, float *pts)
{
    guide_walk W;
    memset(&W, 0, sizeof W);
    hr_posed_centre(tp, W.C);
    (void)b;
    float fw;
    float len = guide_length(r, u, v, seed, &fw);
    float c[3], tmp[3];
    W.fringe = guide_comb(r, v, x0, t, n, fw, c);
    tangential(c, n, tmp);
    if (norm3(tmp) < 1e-6f) memcpy(tmp, t, sizeof tmp);
    float fa = smooth01((fw - 0.4f) / 0.3f);
    float d[3], lift = fa * -0.1f + (1.f - fa) * r->lift;
    for (int k = 0; k < 3; k++) d[k] = tmp[k] * cosf(lift) + n[k] * sinf(lift);
    norm3(d);
    W.len = len;
    W.step = len / (HR_NPTS - 1);
    float stiff = fa + (1.f - fa) * fminf(1.f, len / 0.15f);
    W.curv = r->gravity * (14.f + 16.f * fa) * stiff * stiff; /* 1/m */
    W.shell = 0.001f + 0.012f * r->volume;
    float x[3] = {x0[0], x0[1], x0[2]};
    float grown[HR_NPTS * 3];
    int np = 1;
    memcpy(grown, x, sizeof x);
    W.G[1] = r->s.comb == COMB_PONY ? 0.062f : 0.112f;
    W.G[2] = r->s.comb == COMB_PONY ? -0.097f : -0.078f;
    W.e1[0] = 1.f;
    W.e2[1] = 0.6f;
    W.e2[2] = 0.8f;
    norm3(W.e2);
    for (int i = 1; i < HR_NPTS; i++) {
        float s = (float)i / (HR_NPTS - 1);
        guide_steer(r, &W, x, i, seed, d);
        float xn[3] = {x[0] + W.step * d[0], x[1] + W.step * d[1], x[2] + W.step * d[2]};
        guide_collide(tp, &W, s, xn, d);
        if (r->s.cut_y > -0.99f && xn[1] < r->s.cut_y && i > 3) break;
        memcpy(x, xn, sizeof x);
        memcpy(grown + np * 3, x, sizeof x);
        np++;
    }
    hr_resample_polyline(grown, np, pts);
    guide_wave(r, u, v, n, seed, pts);
}

int hr_style_generate(const hr_params *p, const hr_scalp *s, const hr_mesh *m, int res, hr_style *out, sp_err *err)
{
    memset(out, 0, sizeof *out);
    if (res <= 0) res = 256;
    resolved r;
    resolve(p, &r);
    hr_mesh tm = *m;
    tm.pos = m->tmpl;
    hr_posed *tp;
    if (hr_posed_build(s, &tm, &tp, err)) return sp_err_prefix(err, "hair style %s", hr_style_name(p->style));
    hr_style g;
    if (hr_style_alloc(&g, GUIDE_RES, err)) {
        hr_posed_free(tp);
        return -1;
    }
    float pts[HR_NPTS * 3], tbn[HR_NPTS * 3];
    for (int j = 0; j < GUIDE_RES; j++)
        for (int i = 0; i < GUIDE_RES; i++) {
            float u = ((float)i + 0.5f) / GUIDE_RES, v = ((float)j + 0.5f) / GUIDE_RES, bary[3], x0[3], t[3], b[3], n[3];
            int tri;
            size_t tx = (size_t)j * GUIDE_RES + (size_t)i;
            float fx = 2.f * (u - 0.5f), fy = 2.f * (v - 0.5f);
            if (fx * fx + fy * fy > 1.1f) continue;
            float uc = u, vc = v, rr = sqrtf(fx * fx + fy * fy);
            if (rr > 0.995f) { /* border guides: grow from just inside the disc */
                uc = 0.5f + 0.5f * fx / rr * 0.995f;
                vc = 0.5f + 0.5f * fy / rr * 0.995f;
            }
            if (hr_scalp_locate(s, uc, vc, &tri, bary)) continue;
            hr_posed_frame(tp, tri, bary, x0, t, b, n);
            grow_guide(&r, tp, uc, vc, x0, t, b, n, p->seed, pts);
            for (int q = 0; q < HR_NPTS; q++) {
                float dlt[3] = {pts[q * 3] - x0[0], pts[q * 3 + 1] - x0[1], pts[q * 3 + 2] - x0[2]};
                tbn[q * 3] = dot3(dlt, t);
                tbn[q * 3 + 1] = dot3(dlt, b);
                tbn[q * 3 + 2] = dot3(dlt, n);
            }
            hr_strand_fit_points(tbn, g.coef + tx * HR_NCOEF);
            g.density[tx] = 1.f;
        }
    /* fill guide texels where the head was not found from their neighbours (so bilinear
     * lookups near holes do not pull strands towards zero) */
    for (int round = 0; round < 3; round++)
        for (int j = 0; j < GUIDE_RES; j++)
            for (int i = 0; i < GUIDE_RES; i++) {
                size_t tx = (size_t)j * GUIDE_RES + (size_t)i;
                if (g.density[tx] > 0.f) continue;
                float acc[HR_NCOEF] = {0};
                int cnt = 0;
                for (int q = 0; q < 4; q++) {
                    int a = i + (q == 0) - (q == 1), bb = j + (q == 2) - (q == 3);
                    if (a < 0 || bb < 0 || a >= GUIDE_RES || bb >= GUIDE_RES) continue;
                    size_t nx = (size_t)bb * GUIDE_RES + (size_t)a;
                    if (g.density[nx] != 1.f) continue;
                    for (int k = 0; k < HR_NCOEF; k++) acc[k] += g.coef[nx * HR_NCOEF + (size_t)k];
                    cnt++;
                }
                if (!cnt) continue;
                for (int k = 0; k < HR_NCOEF; k++) g.coef[tx * HR_NCOEF + (size_t)k] = acc[k] / (float)cnt;
                g.density[tx] = 0.5f; /* marks filled (not a source for the next texels this round) */
            }
    hr_posed_free(tp);
    if (hr_style_resize(&g, res, out, err)) {
        hr_style_free(&g);
        return -1;
    }
    hr_style_free(&g);
    float dens = p->style == HR_STYLE_BALD ? 0.f : 1.f;
    for (int j = 0; j < res; j++)
        for (int i = 0; i < res; i++)
            out->density[(size_t)j * (size_t)res + (size_t)i] =
                dens * density_at(((float)i + 0.5f) / (float)res, ((float)j + 0.5f) / (float)res, r.recession, r.s.crown_thin);
    return 0;
}

/* ---------------------------------------------------------------- strands container */

void hr_strands_free(hr_strands *s)
{
    if (!s) return;
    free(s->count);
    free(s->first);
    free(s->xyz);
    free(s->radius);
    free(s->label);
    free(s->melanin);
    memset(s, 0, sizeof *s);
}

static int reserve(hr_strands *s, long nstr, long npts, sp_err *err)
{
    if (s->nstrands + nstr > s->cap_strands) {
        long cap = s->cap_strands ? s->cap_strands : 1024;
        while (cap < s->nstrands + nstr) cap *= 2;
        int *c = realloc(s->count, sizeof(int) * (size_t)cap);
        if (c) s->count = c;
        long *f = realloc(s->first, sizeof(long) * (size_t)cap);
        if (f) s->first = f;
        unsigned char *l = realloc(s->label, (size_t)cap);
        if (l) s->label = l;
        float *m = realloc(s->melanin, sizeof(float) * 2 * (size_t)cap);
        if (m) s->melanin = m;
        if (!c || !f || !l || !m) return sp_err_set(err, "hair: out of memory for %ld strands", cap);
        s->cap_strands = cap;
    }
    if (s->npoints + npts > s->cap_points) {
        long cap = s->cap_points ? s->cap_points : 16384;
        while (cap < s->npoints + npts) cap *= 2;
        float *x = realloc(s->xyz, sizeof(float) * 3 * (size_t)cap);
        if (x) s->xyz = x;
        float *r = realloc(s->radius, sizeof(float) * (size_t)cap);
        if (r) s->radius = r;
        if (!x || !r) return sp_err_set(err, "hair: out of memory for %ld points", cap);
        s->cap_points = cap;
    }
    return 0;
}

/* Appends one strand; pts[k*3], radius tapering from r0 to 30 % at the tip. */
static void push_strand(hr_strands *s, const float *pts, int k, float r0, int label, float eu, float ph)
{
    int i = s->nstrands++;
    s->count[i] = k;
    s->first[i] = s->npoints;
    s->label[i] = (unsigned char)label;
    s->melanin[i * 2] = eu;
    s->melanin[i * 2 + 1] = ph;
    for (int j = 0; j < k; j++) {
        float f = k > 1 ? (float)j / (float)(k - 1) : 0.f;
        memcpy(s->xyz + (s->npoints + j) * 3, pts + j * 3, sizeof(float) * 3);
        s->radius[s->npoints + j] = r0 * (1.f - 0.7f * f * f);
    }
    s->npoints += k;
}

static void strand_colour(const hr_params *p, uint64_t key, float *eu, float *ph)
{
    float g = hash01(p->seed, 21, key);
    float var = 0.85f + 0.3f * hash01(p->seed, 22, key);
    if (g < p->grey) { /* unpigmented strand, a trace of pheomelanin (yellowish white) */
        *eu = 0.02f;
        *ph = 0.05f;
    } else {
        *eu = p->eumelanin * var;
        *ph = p->pheomelanin * var;
    }
}

/* ---------------------------------------------------------------- evaluation */

typedef struct evalctx {
    const hr_style *st;
    const hr_scalp *s;
    const hr_posed *posed;
    int k;
    const float *w;
} evalctx;

/* Evaluates the strand whose root is at scalp (u, v) into pts (k points, head frame);
 * returns 0, or -1 if the head is not there. n_out: root normal. */
static int eval_at(const evalctx *e, float u, float v, float *pts, float *n_out)
{
    int tri;
    float bary[3], root[3], t[3], b[3], n[3], coef[HR_NCOEF], tbn[HR_NPTS * 3];
    if (hr_scalp_locate(e->s, u, v, &tri, bary)) return -1;
    hr_posed_frame(e->posed, tri, bary, root, t, b, n);
    hr_style_sample(e->st, u, v, coef, NULL);
    hr_strand_eval_tbn(coef, e->k, e->w, tbn);
    for (int j = 0; j < e->k; j++)
        for (int c = 0; c < 3; c++)
            pts[j * 3 + c] = root[c] + tbn[j * 3] * t[c] + tbn[j * 3 + 1] * b[c] + tbn[j * 3 + 2] * n[c];
    if (n_out) memcpy(n_out, n, sizeof n);
    return 0;
}

#define CLUMP_RES 40

/* curl: a helix of amplitude curl and `turns` per metre of arc about the evaluated strand */
static void strand_curl(float *pts, int k, const float n[3], float curl, float turns, uint64_t seed, uint64_t cell)
{
    float ph = 6.2832f * hash01(seed, 6, cell), arc = 0.f;
    float tang[3], prev[3];
    memcpy(prev, pts, sizeof prev);
    float base[HR_NPTS * 3];
    memcpy(base, pts, sizeof(float) * 3 * (size_t)k);
    for (int q = 1; q < k; q++) {
        int qa = q - 1, qb = q + 1 < k ? q + 1 : q;
        for (int c = 0; c < 3; c++) tang[c] = base[qb * 3 + c] - base[qa * 3 + c];
        norm3(tang);
        float seg[3] = {base[q * 3] - prev[0], base[q * 3 + 1] - prev[1], base[q * 3 + 2] - prev[2]};
        arc += sqrtf(dot3(seg, seg));
        memcpy(prev, base + q * 3, sizeof prev);
        float e1[3], e2[3];
        cross3(tang, n, e1);
        if (norm3(e1) < 1e-6f) { e1[0] = 1.f; e1[1] = e1[2] = 0.f; }
        cross3(tang, e1, e2);
        float a = 6.2832f * turns * arc + ph, amp = curl * smooth01(arc / 0.015f);
        for (int c = 0; c < 3; c++) pts[q * 3 + c] += amp * (cosf(a) * e1[c] + sinf(a) * e2[c] - cosf(ph) * e1[c] * 0.f);
    }
}

/* frizz: hashed uniform jitter growing towards the tip */
static void strand_frizz(float *pts, int k, float frizz, uint64_t seed, uint64_t cell)
{
    for (int q = 1; q < k; q++) {
        float f = (float)q / (float)(k - 1), a = frizz * 0.004f * f * f * 1.7320508f;
        uint64_t hh = sp_hash3(seed, cell, (uint64_t)q);
        for (int c = 0; c < 3; c++) /* uniform, unit variance, 21 bits each */
            pts[q * 3 + c] += a * ((float)((hh >> (21 * c)) & 0x1fffff) * (2.f / 2097151.f) - 1.f);
    }
}

/* Scalp hair stays out of the face between the brows and the chin (bangs end above the brows):
 * the series smooths the guides' own face avoidance, so it is enforced on every strand, and on
 * every clump guide before strands are pulled towards it. The rule is per strand, not per point:
 * a strand keeps one side (the side its points in front of the face lean to, else its root's),
 * so a wavy strand near the midline cannot zig-zag from cheek to cheek (a point-wise nearest side
 * made long segments across the forehead, nose and cheeks: the "wire cage"). A point is moved
 * out to a half-width that grows with how deep it was (order is kept, so the hair beside the face
 * is a layer, not a sheet), weighted by a smooth fade in height and depth: the old hard clamp to
 * the planes |x| = 7.5 cm between two straight height bounds stacked every such strand into one
 * plane, the faint translucent rectangular panel in front of the cheeks, chin and neck. */
#define FACE_HALF_W 0.075f /* template metres */
static float face_weight(const float l[3])
{
    return smooth01((0.062f - l[1]) / 0.008f) * smooth01((l[1] + 0.13f) / 0.03f) * smooth01(l[2] / 0.015f) *
           smooth01((FACE_HALF_W + 0.05f - fabsf(l[0])) / 0.03f);
}

static void strand_keep_out(const hr_posed *posed, float *pts, int k, float radius_m, uint64_t key)
{
    float loc[HR_NPTS * 3], lean = 0.f;
    int any = 0;
    hr_posed_to_local(posed, pts, loc);
    for (int q = 1; q < k; q++) {
        hr_posed_to_local(posed, pts + q * 3, loc + q * 3);
        float w = face_weight(loc + q * 3);
        lean += w * loc[q * 3];
        any |= w > 0.f;
    }
    if (any) {
        float side;
        if (fabsf(lean) > 1e-4f) side = lean > 0.f ? 1.f : -1.f;
        else if (fabsf(loc[0]) > 1e-4f) side = loc[0] > 0.f ? 1.f : -1.f;
        else side = (key & 1u) ? 1.f : -1.f;
        for (int q = 1; q < k; q++) {
            float *l = loc + q * 3, w = face_weight(l), pen = FACE_HALF_W - side * l[0];
            if (w <= 0.f || pen <= 0.f || side * l[0] < -FACE_HALF_W) continue; /* beside the face on the far side */
            l[0] += w * side * 1.3f * pen;
        }
        /* a long strand has few points (12 for 50 cm): a segment between two points beside the
         * face can still cross it, so the segments' midpoints are pushed too (both ends) */
        for (int pass = 0; pass < 2; pass++)
            for (int q = 1; q < k; q++) {
                float *a = loc + (q - 1) * 3, *b = loc + q * 3;
                float mid[3] = {0.5f * (a[0] + b[0]), 0.5f * (a[1] + b[1]), 0.5f * (a[2] + b[2])};
                float w = face_weight(mid), pen = FACE_HALF_W - side * mid[0];
                if (w <= 0.f || pen <= 0.f) continue;
                if (q > 1) a[0] += w * side * 1.3f * pen;
                b[0] += w * side * 1.3f * pen * (q > 1 ? 1.f : 2.f);
            }
        for (int q = 1; q < k; q++) hr_posed_to_world(posed, loc + q * 3, pts + q * 3);
    }
    for (int q = 1; q < k; q++) hr_posed_push_out(posed, pts + q * 3, 0.0008f + radius_m);
}

int hr_style_evaluate(const hr_style *st, const hr_params *p, const hr_scalp *s, const hr_posed *posed,
                      hr_strands *out, sp_err *err)
{
    resolved r;
    resolve(p, &r);
    double S = 0;
    for (long t = 0; t < (long)st->res * st->res; t++) S += st->density[t];
    if (S <= 0.5 || r.density <= 0.f) return 0;
    double N0 = p->strand_count > 0 ? p->strand_count : S * (256.0 / st->res) * (256.0 / st->res) * r.density;
    if (N0 < 1) return 0;
    int gres = (int)ceil(st->res * sqrt(N0 / S));
    if (gres < 1) gres = 1;
    if (gres > 4096) gres = 4096;
    float curl = fmaxf(0.f, p->curl * expf(0.3f * p->code[10]));
    int k = p->points < 2 ? 2 : (p->points > HR_NPTS ? HR_NPTS : p->points);
    if (curl > 0.f && k < 48) k = 48;
    float *w = malloc(sizeof(float) * HR_NB * (size_t)k);
    float *pts = malloc(sizeof(float) * 3 * (size_t)k);
    float *clump = calloc((size_t)CLUMP_RES * CLUMP_RES * 3 * (size_t)k, sizeof(float));
    unsigned char *cstate = calloc((size_t)CLUMP_RES * CLUMP_RES, 1); /* 0 unknown, 1 ok, 2 none */
    if (!w || !pts || !clump || !cstate) {
        free(w); free(pts); free(clump); free(cstate);
        return sp_err_set(err, "hair: out of memory");
    }
    hr_eval_matrix(k, w);
    evalctx e = {st, s, posed, k, w};
    float clumping = clampf(p->clumping + 0.15f * p->code[11], 0.f, 1.f);
    float frizz = clampf(p->frizz + 0.1f * p->code[12], 0.f, 1.f);
    float turns = p->curl_turns_per_m > 0 ? p->curl_turns_per_m : 25.f;
    uint64_t seed = sp_hash2(p->seed, sp_hash_str("scalp-hair"));
    int rc = 0;
    for (int j = 0; j < gres && !rc; j++)
        for (int i = 0; i < gres; i++) {
            uint64_t cell = (uint64_t)j * 65536u + (uint64_t)i;
            float u = ((float)i + hash01(seed, 1, cell)) / (float)gres, v = ((float)j + hash01(seed, 2, cell)) / (float)gres;
            float fx = 2.f * (u - 0.5f), fy = 2.f * (v - 0.5f);
            if (fx * fx + fy * fy >= 1.f) continue;
            float dens;
            hr_style_sample(st, u, v, NULL, &dens);
            /* density from the texel containing the root (the hairline stays as sharp as the texture) */
            int ti = (int)(u * (float)st->res), tj = (int)(v * (float)st->res);
            ti = ti >= st->res ? st->res - 1 : ti;
            tj = tj >= st->res ? st->res - 1 : tj;
            dens = st->density[(size_t)tj * (size_t)st->res + (size_t)ti];
            if (hash01(seed, 3, cell) >= dens) continue;
            float n[3];
            if (eval_at(&e, u, v, pts, n)) continue;
            /* clumping towards a jittered guide of this clump cell */
            if (clumping > 0.f) {
                int ci = (int)(u * CLUMP_RES), cj = (int)(v * CLUMP_RES);
                ci = ci >= CLUMP_RES ? CLUMP_RES - 1 : ci;
                cj = cj >= CLUMP_RES ? CLUMP_RES - 1 : cj;
                size_t cc = (size_t)cj * CLUMP_RES + (size_t)ci;
                float *g = clump + cc * 3 * (size_t)k;
                if (!cstate[cc]) {
                    float cu = ((float)ci + 0.2f + 0.6f * hash01(seed, 4, cc)) / CLUMP_RES, cv = ((float)cj + 0.2f + 0.6f * hash01(seed, 5, cc)) / CLUMP_RES;
                    cstate[cc] = eval_at(&e, cu, cv, g, NULL) ? 2 : 1;
                    if (cstate[cc] == 1) strand_keep_out(posed, g, k, 0.f, cc);
                }
                if (cstate[cc] == 1)
                    for (int q = 1; q < k; q++) {
                        float f = (float)q / (float)(k - 1), a = clumping * f * sqrtf(f);
                        for (int c = 0; c < 3; c++) pts[q * 3 + c] += a * (g[q * 3 + c] - pts[q * 3 + c]);
                    }
            }
            /* curl: a helix about the strand, after evaluation */
            if (curl > 0.f) strand_curl(pts, k, n, curl, turns, seed, cell);
            if (frizz > 0.f) strand_frizz(pts, k, frizz, seed, cell);
            strand_keep_out(posed, pts, k, p->radius_m, cell);
            if (reserve(out, 1, k, err)) { rc = -1; break; }
            float eu, ph;
            strand_colour(p, cell, &eu, &ph);
            push_strand(out, pts, k, p->radius_m, SP_LABEL_HAIR, eu, ph);
        }
    free(w);
    free(pts);
    free(clump);
    free(cstate);
    return rc;
}

/* ---------------------------------------------------------------- face hair */

enum { G_BROW_R, G_BROW_L, G_LASH_UR, G_LASH_UL, G_LASH_LR, G_LASH_LL, G_BEARD, G_MOUSTACHE, G_GOATEE, G_COUNT };

typedef struct group {
    int n;
    int *tri;
    float *bary;  /* n*3 */
    float *dir;   /* n*2: edge coordinates of the growth direction */
    float *s;     /* n: position along the polyline (lashes, brows), random otherwise */
    float *rnd;   /* n: random in [0,1) */
} group;

struct hr_face {
    group g[G_COUNT];
    int have_brow[2], have_lash[4];
};

void hr_face_free(hr_face *f)
{
    if (!f) return;
    for (int i = 0; i < G_COUNT; i++) {
        free(f->g[i].tri);
        free(f->g[i].bary);
        free(f->g[i].dir);
        free(f->g[i].s);
        free(f->g[i].rnd);
    }
    free(f);
}

static int group_alloc(group *g, int n)
{
    g->n = 0;
    g->tri = malloc(sizeof(int) * (size_t)n);
    g->bary = malloc(sizeof(float) * 3 * (size_t)n);
    g->dir = malloc(sizeof(float) * 2 * (size_t)n);
    g->s = malloc(sizeof(float) * (size_t)n);
    g->rnd = malloc(sizeof(float) * (size_t)n);
    return g->tri && g->bary && g->dir && g->s && g->rnd ? 0 : -1;
}

/* Direction d (in the triangle's plane) as edge coordinates of triangle (a, b, c). */
static void to_edge(const float *a, const float *b, const float *c, const float *d, float *out)
{
    float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    float a11 = dot3(e1, e1), a12 = dot3(e1, e2), a22 = dot3(e2, e2), r1 = dot3(d, e1), r2 = dot3(d, e2);
    float det = a11 * a22 - a12 * a12;
    if (fabsf(det) < 1e-30f) { out[0] = out[1] = 0.f; return; }
    out[0] = (r1 * a22 - r2 * a12) / det;
    out[1] = (r2 * a11 - r1 * a12) / det;
}

static void from_edge(const float *a, const float *b, const float *c, const float *ec, float *d)
{
    for (int k = 0; k < 3; k++) d[k] = ec[0] * (b[k] - a[k]) + ec[1] * (c[k] - a[k]);
    norm3(d);
}

/* Distance from p to a polyline and the arc fraction and tangent there. */
static float poly_dist(const float *pl, int n, const float *p, float *frac, float *tan)
{
    float best = 1e30f, total = 0.f, acc = 0.f, bestacc = 0.f;
    for (int i = 0; i + 1 < n; i++) {
        const float *a = pl + i * 3, *b = pl + i * 3 + 3;
        float ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        total += sqrtf(dot3(ab, ab));
    }
    for (int i = 0; i + 1 < n; i++) {
        const float *a = pl + i * 3, *b = pl + i * 3 + 3;
        float ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
        float l2 = dot3(ab, ab), l = sqrtf(l2);
        float t = l2 > 0.f ? clampf(dot3(ap, ab) / l2, 0.f, 1.f) : 0.f;
        float q[3] = {a[0] + t * ab[0] - p[0], a[1] + t * ab[1] - p[1], a[2] + t * ab[2] - p[2]};
        float dd = sqrtf(dot3(q, q));
        if (dd < best) {
            best = dd;
            bestacc = acc + t * l;
            if (tan) { memcpy(tan, ab, sizeof ab); norm3(tan); }
        }
        acc += l;
    }
    if (frac) *frac = total > 0.f ? bestacc / total : 0.f;
    return best;
}

/* Facial hair regions on the ICT template, in centimetres (measured on the neutral mesh:
 * lips x in [-2.55, 2.55], y in [-4.4, -2.4]; nose base y -1.2; chin (0, -7.6, 10.4)). */
static int in_lips(const float *q) { float a = q[0] / 2.9f, b = (q[1] + 3.4f) / 1.25f; return a * a + b * b < 1.f; }
static int in_moustache(const float *q)
{
    return fabsf(q[0]) < 3.0f && q[1] > -3.2f && q[1] < -1.35f - 0.1f * fabsf(q[0]) && q[2] > 8.f && !in_lips(q) &&
           !(fabsf(q[0]) < 1.9f && q[1] > -1.6f);
}
static int in_goatee(const float *q)
{
    return fabsf(q[0]) < 2.3f - 0.1f * (q[1] < -6.f ? (-6.f - q[1]) : 0.f) && q[1] < -3.6f && q[1] > -8.6f &&
           q[2] > 7.f && !in_lips(q);
}
static int in_beard(const float *q)
{
    float ax = fabsf(q[0]);
    if (q[1] > -1.0f + 0.45f * ax || q[1] < -11.f) return 0;
    if (q[2] < -0.3f || (ax > 6.0f && q[2] < 1.0f)) return 0; /* stays clear of the ear */
    if (q[1] < -7.0f && (q[2] < 1.5f || ax > 6.0f)) return 0; /* neck: front only */
    if (ax < 1.9f && q[1] > -1.6f) return 0;                   /* nostrils */
    if (in_lips(q)) return 0;
    return 1;
}

static void sample_tri_point(const float *a, const float *b, const float *c, float r1, float r2, float *bary)
{
    (void)a; (void)b; (void)c;
    float s = sqrtf(r1);
    bary[0] = 1.f - s;
    bary[1] = s * (1.f - r2);
    bary[2] = s * r2;
}

/* Area-weighted sampling of points on the outer triangles whose template point (cm) passes
 * `pred`, directions from `dirf`. */
typedef int (*region_fn)(const float *q_cm);

static int sample_region(const hr_mesh *m, const unsigned char *outer, region_fn pred, int want, uint64_t seed,
                         int dirmode, group *g)
{
    /* candidate triangles: centroid within 0.6 cm of passing (test centroid and corners) */
    int nt = m->ntris;
    double *cdf = malloc(sizeof(double) * (size_t)nt);
    if (!cdf) return -1;
    double acc = 0;
    float s = m->unit_m / 0.01f; /* mesh units -> cm */
    for (int t = 0; t < nt; t++) {
        const int *v = m->tris + t * 3;
        const float *a = m->tmpl + v[0] * 3, *b = m->tmpl + v[1] * 3, *c = m->tmpl + v[2] * 3;
        int ok = 0;
        if (outer[t]) {
            float q[4][3];
            for (int k = 0; k < 3; k++) {
                q[0][k] = a[k] * s; q[1][k] = b[k] * s; q[2][k] = c[k] * s;
                q[3][k] = (a[k] + b[k] + c[k]) / 3.f * s;
            }
            ok = pred(q[0]) || pred(q[1]) || pred(q[2]) || pred(q[3]);
        }
        if (ok) {
            float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, n[3];
            cross3(e1, e2, n);
            acc += 0.5 * sqrt(dot3(n, n));
        }
        cdf[t] = acc;
    }
    if (group_alloc(g, want)) { free(cdf); return -1; }
    if (acc <= 0) { free(cdf); return 0; }
    int tries = 0;
    while (g->n < want && tries < want * 20) {
        tries++;
        double x = hash01(seed, 1, (uint64_t)tries) * acc;
        int lo = 0, hi = nt - 1;
        while (lo < hi) { int mid = (lo + hi) / 2; if (cdf[mid] < x) lo = mid + 1; else hi = mid; }
        const int *v = m->tris + lo * 3;
        const float *a = m->tmpl + v[0] * 3, *b = m->tmpl + v[1] * 3, *c = m->tmpl + v[2] * 3;
        float bary[3], q[3];
        sample_tri_point(a, b, c, hash01(seed, 2, (uint64_t)tries), hash01(seed, 3, (uint64_t)tries), bary);
        for (int k = 0; k < 3; k++) q[k] = (bary[0] * a[k] + bary[1] * b[k] + bary[2] * c[k]) * s;
        if (!pred(q)) continue;
        /* direction: beard/goatee down the skin (slightly forward under the chin), moustache down and out */
        float d[3] = {0.f, -1.f, 0.f};
        if (dirmode == 1) d[0] = q[0] > 0 ? 0.6f : -0.6f;
        if (dirmode == 0 && q[1] < -6.5f) d[2] = 0.6f;
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, n[3];
        cross3(e1, e2, n);
        norm3(n);
        float dt[3];
        tangential(d, n, dt);
        norm3(dt);
        int i = g->n++;
        g->tri[i] = lo;
        memcpy(g->bary + i * 3, bary, sizeof bary);
        to_edge(a, b, c, dt, g->dir + i * 2);
        g->s[i] = 0.f;
        g->rnd[i] = hash01(seed, 4, (uint64_t)tries);
    }
    free(cdf);
    return 0;
}

/* Brow roots: points within a tapering band around the brow polyline. */
static int sample_brow(const hr_mesh *m, const unsigned char *outer, const float *pl_m, int npl, int want, uint64_t seed,
                       group *g)
{
    if (group_alloc(g, want)) return -1;
    if (npl < 2) return 0;
    int nt = m->ntris;
    double *cdf = malloc(sizeof(double) * (size_t)nt);
    if (!cdf) return -1;
    double acc = 0;
    for (int t = 0; t < nt; t++) {
        const int *v = m->tris + t * 3;
        float a[3], b[3], c[3], ctr[3];
        for (int k = 0; k < 3; k++) {
            a[k] = m->tmpl[v[0] * 3 + k] * m->unit_m;
            b[k] = m->tmpl[v[1] * 3 + k] * m->unit_m;
            c[k] = m->tmpl[v[2] * 3 + k] * m->unit_m;
            ctr[k] = (a[k] + b[k] + c[k]) / 3.f;
        }
        if (outer[t] && poly_dist(pl_m, npl, ctr, NULL, NULL) < 0.012f) {
            float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, n[3];
            cross3(e1, e2, n);
            acc += 0.5 * sqrt(dot3(n, n));
        }
        cdf[t] = acc;
    }
    int tries = 0;
    while (acc > 0 && g->n < want && tries < want * 40) {
        tries++;
        double x = hash01(seed, 1, (uint64_t)tries) * acc;
        int lo = 0, hi = nt - 1;
        while (lo < hi) { int mid = (lo + hi) / 2; if (cdf[mid] < x) lo = mid + 1; else hi = mid; }
        const int *v = m->tris + lo * 3;
        float a[3], b[3], c[3], q[3], bary[3], tan[3], frac;
        for (int k = 0; k < 3; k++) {
            a[k] = m->tmpl[v[0] * 3 + k] * m->unit_m;
            b[k] = m->tmpl[v[1] * 3 + k] * m->unit_m;
            c[k] = m->tmpl[v[2] * 3 + k] * m->unit_m;
        }
        sample_tri_point(a, b, c, hash01(seed, 2, (uint64_t)tries), hash01(seed, 3, (uint64_t)tries), bary);
        for (int k = 0; k < 3; k++) q[k] = bary[0] * a[k] + bary[1] * b[k] + bary[2] * c[k];
        float dist = poly_dist(pl_m, npl, q, &frac, tan);
        float half = 0.0055f - 0.003f * frac; /* thick at the inner end */
        if (dist > half) continue;
        /* inner hairs point up, outer ones along the brow towards the temple, slightly down */
        float up[3] = {0.f, 1.f, 0.f}, d[3];
        float wu = 1.f - smooth01(frac / 0.35f);
        for (int k = 0; k < 3; k++) d[k] = wu * up[k] + (1.f - wu) * tan[k] - 0.15f * (1.f - wu) * up[k];
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, n[3], dt[3];
        cross3(e1, e2, n);
        norm3(n);
        tangential(d, n, dt);
        norm3(dt);
        int i = g->n++;
        g->tri[i] = lo;
        memcpy(g->bary + i * 3, bary, sizeof bary);
        to_edge(a, b, c, dt, g->dir + i * 2);
        g->s[i] = frac;
        g->rnd[i] = hash01(seed, 4, (uint64_t)tries);
    }
    free(cdf);
    return 0;
}

/* Lash roots: points along the lid-margin polyline snapped to the nearest outer triangle. */
static int sample_lash(const hr_mesh *m, const unsigned char *outer, const float *pl_m, int npl, int want, int upper,
                       uint64_t seed, group *g)
{
    if (group_alloc(g, want)) return -1;
    if (npl < 2) return 0;
    /* candidate triangles near the polyline */
    int nt = m->ntris, nc = 0;
    int *cand = malloc(sizeof(int) * (size_t)nt);
    if (!cand) return -1;
    for (int t = 0; t < nt; t++) {
        if (!outer[t]) continue;
        const int *v = m->tris + t * 3;
        float ctr[3];
        for (int k = 0; k < 3; k++)
            ctr[k] = (m->tmpl[v[0] * 3 + k] + m->tmpl[v[1] * 3 + k] + m->tmpl[v[2] * 3 + k]) / 3.f * m->unit_m;
        if (poly_dist(pl_m, npl, ctr, NULL, NULL) < 0.008f) cand[nc++] = t;
    }
    double total = 0;
    for (int i = 0; i + 1 < npl; i++) {
        float d[3] = {pl_m[i * 3 + 3] - pl_m[i * 3], pl_m[i * 3 + 4] - pl_m[i * 3 + 1], pl_m[i * 3 + 5] - pl_m[i * 3 + 2]};
        total += sqrtf(dot3(d, d));
    }
    for (int q = 0; q < want && nc > 0; q++) {
        float frac = 0.12f + 0.84f * ((float)q + hash01(seed, 1, (uint64_t)q)) / (float)want; /* few lashes at the inner corner */
        /* point at arc fraction frac */
        double target = frac * total, acc = 0;
        float p[3] = {pl_m[0], pl_m[1], pl_m[2]}, tan[3] = {1, 0, 0};
        for (int i = 0; i + 1 < npl; i++) {
            float d[3] = {pl_m[i * 3 + 3] - pl_m[i * 3], pl_m[i * 3 + 4] - pl_m[i * 3 + 1], pl_m[i * 3 + 5] - pl_m[i * 3 + 2]};
            float l = sqrtf(dot3(d, d));
            if (acc + l >= target || i + 2 == npl) {
                float f = l > 0 ? clampf((float)((target - acc) / l), 0.f, 1.f) : 0.f;
                for (int k = 0; k < 3; k++) p[k] = pl_m[i * 3 + k] + f * d[k];
                memcpy(tan, d, sizeof tan);
                norm3(tan);
                break;
            }
            acc += l;
        }
        /* nearest point on the candidate triangles (projection, clamped barycentrics) */
        float best = 1e30f, bb[3] = {1, 0, 0};
        int bt = -1;
        for (int ci = 0; ci < nc; ci++) {
            const int *v = m->tris + cand[ci] * 3;
            float a[3], b[3], c[3];
            for (int k = 0; k < 3; k++) {
                a[k] = m->tmpl[v[0] * 3 + k] * m->unit_m;
                b[k] = m->tmpl[v[1] * 3 + k] * m->unit_m;
                c[k] = m->tmpl[v[2] * 3 + k] * m->unit_m;
            }
            float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            float ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]}, ec[2];
            to_edge(a, b, c, ap, ec);
            float l1 = clampf(ec[0], 0.f, 1.f), l2 = clampf(ec[1], 0.f, 1.f);
            if (l1 + l2 > 1.f) { float sum = l1 + l2; l1 /= sum; l2 /= sum; }
            float qq[3];
            for (int k = 0; k < 3; k++) qq[k] = a[k] + l1 * e1[k] + l2 * e2[k] - p[k];
            float dd = dot3(qq, qq);
            if (dd < best) { best = dd; bt = cand[ci]; bb[0] = 1.f - l1 - l2; bb[1] = l1; bb[2] = l2; }
        }
        if (bt < 0) continue;
        const int *v = m->tris + bt * 3;
        float a[3], b[3], c[3];
        for (int k = 0; k < 3; k++) {
            a[k] = m->tmpl[v[0] * 3 + k] * m->unit_m;
            b[k] = m->tmpl[v[1] * 3 + k] * m->unit_m;
            c[k] = m->tmpl[v[2] * 3 + k] * m->unit_m;
        }
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, n[3], dt[3];
        cross3(e1, e2, n);
        norm3(n);
        float up[3] = {0.f, upper ? 1.f : -1.f, 0.f};
        tangential(up, n, dt);
        norm3(dt);
        int i = g->n++;
        g->tri[i] = bt;
        memcpy(g->bary + i * 3, bb, sizeof bb);
        to_edge(a, b, c, dt, g->dir + i * 2);
        g->s[i] = frac;
        g->rnd[i] = hash01(seed, 5, (uint64_t)q);
    }
    free(cand);
    return 0;
}

int hr_face_build(const hr_mesh *m, const hr_face_marks *marks, hr_face **out, sp_err *err)
{
    *out = NULL;
    hr_face *f = calloc(1, sizeof *f);
    unsigned char *outer = malloc((size_t)m->ntris);
    if (!f || !outer) {
        free(f); free(outer);
        return sp_err_set(err, "hair face: out of memory");
    }
    for (int t = 0; t < m->ntris; t++) {
        outer[t] = m->tri_label ? (unsigned char)hr_label_is_outer(m->tri_label[t]) : 1;
        if (m->tri_outer) outer[t] = m->tri_outer[t] != 0;
    }
    uint64_t seed = sp_hash_str("face-hair");
    int rc = 0;
    for (int side = 0; side < 2 && !rc; side++) {
        float *pl[3] = {NULL, NULL, NULL};
        int np[3] = {marks->nbrow[side], marks->nupper[side], marks->nlower[side]};
        const float *src[3] = {marks->brow[side], marks->upper[side], marks->lower[side]};
        for (int q = 0; q < 3; q++) {
            if (np[q] < 2 || !src[q]) { np[q] = 0; continue; }
            pl[q] = malloc(sizeof(float) * 3 * (size_t)np[q]);
            if (!pl[q]) { rc = -1; break; }
            for (int i = 0; i < 3 * np[q]; i++) pl[q][i] = src[q][i] * m->unit_m;
        }
        if (!rc) rc = sample_brow(m, outer, pl[0], np[0], 260, sp_hash2(seed, 10 + (uint64_t)side), &f->g[G_BROW_R + side]);
        if (!rc) rc = sample_lash(m, outer, pl[1], np[1], 90, 1, sp_hash2(seed, 20 + (uint64_t)side), &f->g[G_LASH_UR + side]);
        if (!rc) rc = sample_lash(m, outer, pl[2], np[2], 45, 0, sp_hash2(seed, 30 + (uint64_t)side), &f->g[G_LASH_LR + side]);
        for (int q = 0; q < 3; q++) free(pl[q]);
    }
    /* Root counts: a beard carries ~40-80 follicles per cm^2 over its ~200 cm^2 (issue 18: the
     * old 16000 / 2500 / 3500 left the skin showing through a full beard at 256^2). */
    if (!rc) rc = sample_region(m, outer, in_beard, 24000, sp_hash2(seed, 40), 0, &f->g[G_BEARD]);
    if (!rc) rc = sample_region(m, outer, in_moustache, 3500, sp_hash2(seed, 41), 1, &f->g[G_MOUSTACHE]);
    if (!rc) rc = sample_region(m, outer, in_goatee, 5000, sp_hash2(seed, 42), 0, &f->g[G_GOATEE]);
    free(outer);
    if (rc) {
        hr_face_free(f);
        return sp_err_set(err, "hair face: out of memory");
    }
    *out = f;
    return 0;
}

/* Grows k points from root along the skin: direction d, lifted by lift0 at the root and
 * bending back towards the skin (flat hair), or curving up/down for lashes. */
static void grow_short(const hr_posed *posed, const float *root, const float *n, const float *d, float len, float lift0,
                       float bend, int k, float *pts, int push)
{
    float dir[3];
    for (int c = 0; c < 3; c++) dir[c] = d[c] * cosf(lift0) + n[c] * sinf(lift0);
    memcpy(pts, root, sizeof(float) * 3);
    float step = len / (float)(k - 1);
    for (int j = 1; j < k; j++) {
        for (int c = 0; c < 3; c++) pts[j * 3 + c] = pts[(j - 1) * 3 + c] + step * dir[c];
        /* rotate dir in the (d, n) plane by -bend per step (towards the skin when bend > 0) */
        float a = dot3(dir, d), b = dot3(dir, n);
        float ang = atan2f(b, a) - bend;
        for (int c = 0; c < 3; c++) dir[c] = d[c] * cosf(ang) + n[c] * sinf(ang);
        if (push) hr_posed_push_out(posed, pts + j * 3, 0.0004f);
    }
}

int hr_face_evaluate(const hr_face *f, const hr_params *p, const hr_posed *posed, hr_strands *out, sp_err *err)
{
    uint64_t seed = sp_hash2(p->seed, sp_hash_str("face-eval"));
    float pts[16 * 3];
    for (int gi = 0; gi < G_COUNT; gi++) {
        const group *g = &f->g[gi];
        float keep = 1.f, len = 0.f, r0 = 0.f, lift = 0.f, bend = 0.f;
        int k = 5, label = SP_LABEL_FACIAL_HAIR, push = 1;
        float eu = p->eumelanin, ph = p->pheomelanin;
        if (gi == G_BROW_R || gi == G_BROW_L) {
            keep = p->brow_density;
            len = p->brow_length;
            r0 = 45e-6f;
            lift = 0.35f;
            bend = 0.12f;
            label = gi == G_BROW_R ? SP_LABEL_EYEBROW_HAIR_RIGHT : SP_LABEL_EYEBROW_HAIR_LEFT;
            eu *= 1.15f;
        } else if (gi >= G_LASH_UR && gi <= G_LASH_LL) {
            keep = p->lash_length > 0.f ? 1.f : 0.f;
            len = p->lash_length * (gi <= G_LASH_UL ? 1.f : 0.45f);
            r0 = 50e-6f;
            lift = 1.2f; /* out of the lid margin, then curving up (upper) or down (lower) */
            bend = 0.25f;
            label = SP_LABEL_EYELASHES;
            k = 6;
            eu = fmaxf(eu * 1.3f, 2.0f); /* lashes stay dark */
        } else {
            int fa = p->facial;
            int on = (gi == G_BEARD && (fa == HR_FACIAL_BEARD || fa == HR_FACIAL_STUBBLE)) ||
                     (gi == G_MOUSTACHE && (fa == HR_FACIAL_MOUSTACHE || fa == HR_FACIAL_GOATEE || fa == HR_FACIAL_BEARD)) ||
                     (gi == G_GOATEE && (fa == HR_FACIAL_GOATEE || fa == HR_FACIAL_BEARD));
            if (!on) continue;
            keep = p->facial_density;
            float dl = fa == HR_FACIAL_STUBBLE ? 0.0015f : (fa == HR_FACIAL_BEARD ? 0.02f : 0.012f);
            len = p->facial_length > 0.f ? p->facial_length : dl;
            /* beard fibres are coarser than scalp hair: 100-150 um across (scalp ~80), so a
             * 60 um root radius; stubble is the same fibre cut short */
            if (fa == HR_FACIAL_STUBBLE) { keep *= 0.9f; k = 3; lift = 0.6f; bend = 0.f; r0 = 50e-6f; }
            else { lift = 0.5f; bend = 0.06f * (20.f / (float)k) * fminf(1.f, len / 0.01f); r0 = 60e-6f; }
            if (fa == HR_FACIAL_BEARD && gi == G_BEARD) k = 8;
        }
        if (keep <= 0.f || len <= 0.f || g->n == 0) continue;
        if (reserve(out, g->n, (long)g->n * k, err)) return -1;
        for (int i = 0; i < g->n; i++) {
            if (g->rnd[i] >= keep) continue;
            float a[3], b[3], c[3], root[3], t[3], bt[3], n[3], d[3];
            hr_posed_tri(posed, g->tri[i], a, b, c);
            hr_posed_frame(posed, g->tri[i], g->bary + i * 3, root, t, bt, n);
            from_edge(a, b, c, g->dir + i * 2, d);
            tangential(d, n, t);
            if (norm3(t) < 1e-6f) continue;
            float l = len * (0.7f + 0.5f * hash01(seed, (uint64_t)gi, (uint64_t)i));
            if (gi >= G_LASH_UR && gi <= G_LASH_LL) {
                float s = g->s[i];
                l *= 0.55f + 0.45f * sinf(PI_F * fminf(1.f, s * 1.15f)); /* longest towards the outer third */
                if (s > 0.9f) l *= 0.8f;
            } else if (gi == G_BROW_R || gi == G_BROW_L) {
                l *= 0.7f + 0.5f * (1.f - g->s[i]);
            }
            grow_short(posed, root, n, t, l, lift, bend / (float)(k - 1) * 5.f, k, pts, push);
            float e = eu, q = ph;
            if (gi != G_BROW_R && gi != G_BROW_L && !(gi >= G_LASH_UR && gi <= G_LASH_LL)) strand_colour(p, (uint64_t)i * 31u + (uint64_t)gi, &e, &q);
            push_strand(out, pts, k, r0, label, e, q);
        }
    }
    return 0;
}

/* Nothing non-finite leaves hair generation for the renderer (Embree aborts on it): hm_eval
 * guarantees a finite head, but a degenerate triangle or an extreme parameter can still make
 * a zero-length frame. One pass over the points: ~3 ms for 560k points, 0.3% of generation. */
static int check_strands(const hr_strands *s, sp_err *err)
{
    for (int i = 0; i < s->nstrands; i++)
        for (int j = 0; j < s->count[i]; j++) {
            long q = s->first[i] + j;
            const float *x = s->xyz + 3 * q;
            if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(x[2]) || !isfinite(s->radius[q]))
                return sp_err_input(err, "hair generation produced a non-finite point (strand %d, point %d): the head "
                                    "mesh or hair parameters are corrupt", i, j);
        }
    return 0;
}

int hr_generate(const hr_params *p, const hr_scalp *s, const hr_face *face, const hr_mesh *m, hr_strands *out,
                sp_err *err)
{
    memset(out, 0, sizeof *out);
    hr_posed *posed;
    if (hr_posed_build(s, m, &posed, err)) return -1;
    int rc = 0;
    if (p->style != HR_STYLE_BALD && p->density > 0.f) {
        hr_style st;
        rc = hr_style_generate(p, s, m, 256, &st, err);
        if (!rc) {
            rc = hr_style_evaluate(&st, p, s, posed, out, err);
            hr_style_free(&st);
        }
    }
    if (!rc && face) rc = hr_face_evaluate(face, p, posed, out, err);
    if (!rc) rc = check_strands(out, err);
    hr_posed_free(posed);
    if (rc) hr_strands_free(out);
    return rc;
}

int hr_strands_lod(const hr_strands *src, long budget, uint64_t seed, hr_strands *dst, sp_err *err)
{
    memset(dst, 0, sizeof *dst);
    long nhair = 0;
    for (int i = 0; i < src->nstrands; i++) nhair += src->label[i] == SP_LABEL_HAIR;
    float keep = budget >= nhair || nhair == 0 ? 1.f : (float)budget / (float)nhair;
    /* projected coverage of sub-pixel strands is count x width x length, so keeping a fraction
     * q and widening the kept ones by 1/q keeps it (until strands overlap, which widening makes
     * more likely: the price of the approximation, measured in the tests) */
    float widen = 1.f / keep;
    if (reserve(dst, src->nstrands, src->npoints, err)) return -1;
    for (int i = 0; i < src->nstrands; i++) {
        int hair = src->label[i] == SP_LABEL_HAIR;
        if (hair && keep < 1.f && hash01(seed, 77, (uint64_t)i) >= keep) continue;
        const float *x = src->xyz + src->first[i] * 3;
        int j = dst->nstrands++;
        dst->count[j] = src->count[i];
        dst->first[j] = dst->npoints;
        dst->label[j] = src->label[i];
        dst->melanin[j * 2] = src->melanin[i * 2];
        dst->melanin[j * 2 + 1] = src->melanin[i * 2 + 1];
        memcpy(dst->xyz + dst->npoints * 3, x, sizeof(float) * 3 * (size_t)src->count[i]);
        for (int q = 0; q < src->count[i]; q++)
            dst->radius[dst->npoints + q] = src->radius[src->first[i] + q] * (hair ? widen : 1.f);
        dst->npoints += src->count[i];
    }
    return 0;
}
