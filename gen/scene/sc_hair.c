/* sc_hair: widening, level of detail, melanin bins and curve sets; see sc_hair.h.
 *
 * A bin is the pair (round(6 ln(eu + 0.02)), round(6 ph)); its material gets the bin centre's
 * concentrations. Bins are kept in a small open-addressing hash table keyed by the pair (a head
 * has a handful, a pathological input one per strand), numbered in order of first use so the
 * materials' order does not depend on the table. */
#include "sc_hair.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sp_labels.h"

#define LOD_K 0.5f /* strands per square pixel of face height */

/* The fibre's lobes from measurements (Marschner et al. 2003: R longitudinal width beta_R
 * 5-10 deg, R shift alpha_R -5..-10 deg, TT beta_R/2 and -alpha_R/2, TRT 2 beta_R and
 * -3/2 alpha_R). In Chiang's model the R lobe's width is sqrt(v), v = (0.726 b + 0.812 b^2 +
 * 3.7 b^20)^2 for beta_m = b, TT sqrt(v)/2, TRT 2 sqrt(v); the shifts are -2, +1 and +4 times
 * the cuticle tilt. beta_m 0.195 gives R 9.9 deg (TT 5, TRT 20): the broad end of the measured
 * range, the least glitter a measured fibre allows (the old 0.3 was 16.7 deg, outside it); a
 * tilt of 3 deg shifts R by -6 deg (the old 2 deg: -4, outside). Grey (unpigmented) strands,
 * beards and stubble are the same keratin fibre and take the same lobes; their glitter is the
 * variance of long hair-hair paths, which the hair clamp (docs/render.md) bounds. */
#define SC_HAIR_BETA_M 0.195f
#define SC_HAIR_CUTICLE_TILT_DEG 3.0f

float sc_hair_widen(hr_strands *s)
{
    long nh = 0;
    for (int i = 0; i < s->nstrands; i++) nh += s->label[i] == SP_LABEL_HAIR;
    float widen = nh > 0 && nh < SC_HAIR_FULL_HEAD ? fminf(4.f, (float)SC_HAIR_FULL_HEAD / (float)nh) : 1.f;
    if (widen == 1.f) return widen;
    for (int i = 0; i < s->nstrands; i++)
        if (s->label[i] == SP_LABEL_HAIR)
            for (int q = 0; q < s->count[i]; q++) s->radius[s->first[i] + q] *= widen;
    return widen;
}

long sc_hair_lod_budget(float face_px)
{
    long budget = (long)(LOD_K * face_px * face_px);
    return budget < 2000 ? 2000 : budget;
}

/* Coverage-preserving level of detail: the kept strands are widened by n / kept, which keeps the
 * mean coverage (count x width x length), but few wide strands leave the same mean with more
 * variance: at 256^2 a 33k-strand style cut to ~10k strands widened 3.3x (on top of sc_hair_widen)
 * read as a sparse mesh with see-through gaps over the scalp. So the LOD never widens by more than
 * SC_HAIR_LOD_MAX_WIDEN: it keeps max(budget, n / SC_HAIR_LOD_MAX_WIDEN) strands. */
int sc_hair_lod(const hr_strands *src, float face_px, uint64_t seed, hr_strands *dst, sp_err *err)
{
    long nh = 0;
    for (int i = 0; i < src->nstrands; i++) nh += src->label[i] == SP_LABEL_HAIR;
    long budget = sc_hair_lod_budget(face_px), floor_n = (long)ceilf((float)nh / SC_HAIR_LOD_MAX_WIDEN);
    return hr_strands_lod(src, budget > floor_n ? budget : floor_n, seed, dst, err);
}

typedef struct bin_table {
    int *slot_bin;  /* [cap] bin index + 1, 0 = empty */
    int (*key)[2];  /* [n] */
    int cap, n, keycap;
} bin_table;

static uint32_t key_hash(int ke, int kp)
{
    uint32_t h = (uint32_t)ke * 0x9E3779B1u ^ ((uint32_t)kp + 0x7F4A7C15u) * 0x85EBCA77u;
    return h ^ (h >> 15);
}

static int bin_grow(bin_table *t)
{
    int ncap = t->cap ? 2 * t->cap : 64;
    int *ns = calloc((size_t)ncap, sizeof *ns);
    if (!ns) return -1;
    for (int b = 0; b < t->n; b++) {
        uint32_t i = key_hash(t->key[b][0], t->key[b][1]) & (uint32_t)(ncap - 1);
        while (ns[i]) i = (i + 1) & (uint32_t)(ncap - 1);
        ns[i] = b + 1;
    }
    free(t->slot_bin);
    t->slot_bin = ns;
    t->cap = ncap;
    return 0;
}

/* The bin of (ke, kp), added if new; -1 on allocation failure. */
static int bin_of(bin_table *t, int ke, int kp)
{
    if (2 * (t->n + 1) > t->cap && bin_grow(t)) return -1;
    uint32_t i = key_hash(ke, kp) & (uint32_t)(t->cap - 1);
    for (; t->slot_bin[i]; i = (i + 1) & (uint32_t)(t->cap - 1)) {
        int b = t->slot_bin[i] - 1;
        if (t->key[b][0] == ke && t->key[b][1] == kp) return b;
    }
    if (t->n == t->keycap) {
        int nk = t->keycap ? 2 * t->keycap : 16;
        int(*k)[2] = realloc(t->key, sizeof *k * (size_t)nk);
        if (!k) return -1;
        t->key = k;
        t->keycap = nk;
    }
    t->key[t->n][0] = ke;
    t->key[t->n][1] = kp;
    t->slot_bin[i] = ++t->n;
    return t->n - 1;
}

int sc_hair_bins(const hr_strands *hs, int32_t *strand_bin, float **bin_melanin, int *nbins, sp_err *err)
{
    bin_table t = {0};
    *bin_melanin = NULL;
    *nbins = 0;
    for (int i = 0; i < hs->nstrands; i++) {
        float eu = hs->melanin[2 * i], ph = hs->melanin[2 * i + 1];
        if (!isfinite(eu) || !isfinite(ph) || eu < 0 || ph < 0 || eu > 1e6f || ph > 1e6f) {
            free(t.slot_bin);
            free(t.key);
            return sp_err_input(err, "hair: strand %d has melanin (%g, %g), expected finite concentrations >= 0",
                                i, (double)eu, (double)ph);
        }
        int ke = (int)floorf(logf(eu + 0.02f) * 6.f + 0.5f), kp = (int)floorf(ph * 6.f + 0.5f);
        int b = bin_of(&t, ke, kp);
        if (b < 0) {
            free(t.slot_bin);
            free(t.key);
            return sp_err_set(err, "hair: out of memory (melanin bins)");
        }
        strand_bin[i] = b;
    }
    free(t.slot_bin);
    float *mel = malloc(sizeof *mel * 2 * (size_t)(t.n ? t.n : 1));
    if (!mel) {
        free(t.key);
        return sp_err_set(err, "hair: out of memory (melanin bins)");
    }
    for (int b = 0; b < t.n; b++) {
        mel[2 * b] = fmaxf(0.f, expf((float)t.key[b][0] / 6.f) - 0.02f);
        mel[2 * b + 1] = (float)t.key[b][1] / 6.f;
    }
    free(t.key);
    *bin_melanin = mel;
    *nbins = t.n;
    return 0;
}

int sc_add_strands(rt_scene *scene, const hr_strands *hs, int flat, enum rt_curve_basis basis, sp_err *err)
{
    if (hs->nstrands == 0) return 0;
    int32_t *smat = malloc(sizeof(int32_t) * (size_t)hs->nstrands);
    int32_t *spts = malloc(sizeof(int32_t) * (size_t)hs->nstrands);
    uint16_t *slab = malloc(sizeof(uint16_t) * (size_t)hs->nstrands);
    float *pts = malloc(sizeof(float) * 4 * (size_t)hs->npoints);
    float *mel = NULL;
    int nb = 0, rc = 0;
    if (!smat || !spts || !slab || !pts) rc = sp_err_set(err, "hair: out of memory");
    if (!rc) rc = sc_hair_bins(hs, smat, &mel, &nb, err);
    if (!rc) {
        /* bin b -> material index; smat is rewritten in place */
        int first = -1;
        for (int b = 0; b < nb && !rc; b++) {
            rt_material m = rt_material_default(RT_MAT_HAIR);
            m.eumelanin = mel[2 * b];
            m.pheomelanin = mel[2 * b + 1];
            m.hair_roughness = SC_HAIR_BETA_M;
            m.cuticle_tilt_deg = SC_HAIR_CUTICLE_TILT_DEG;
            int id = rt_scene_add_material(scene, &m, err);
            if (id < 0) rc = -1;
            else if (b == 0) first = id;
            else if (id != first + b) rc = sp_err_set(err, "hair: material indices not consecutive");
        }
        for (int i = 0; i < hs->nstrands && !rc; i++) {
            smat[i] += first;
            spts[i] = hs->count[i];
            slab[i] = hs->label[i];
        }
    }
    if (!rc) {
        for (long q = 0; q < hs->npoints; q++) {
            memcpy(pts + 4 * q, hs->xyz + 3 * q, sizeof(float) * 3);
            pts[4 * q + 3] = hs->radius[q];
        }
        rt_curves_desc cd = {0};
        cd.num_strands = hs->nstrands;
        cd.strand_points = spts;
        cd.points = pts;
        cd.strand_material = smat;
        cd.strand_label = slab;
        cd.shape = flat ? RT_CURVE_FLAT : RT_CURVE_ROUND;
        cd.basis = basis;
        if (rt_scene_add_curves(scene, &cd, err) < 0) rc = -1;
    }
    free(smat);
    free(spts);
    free(slab);
    free(pts);
    free(mel);
    return rc ? -1 : nb;
}
