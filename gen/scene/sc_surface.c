/* sc_surface: the adapter from an evaluated head to appearance's surface; see sc_surface.h.
 *
 * The kind and region arrays are translated once per surface (one byte per triangle each);
 * everything else is borrowed. The anchors come from the MediaPipe landmarks when the outer eye
 * corners (landmarks 33 and 263) sit a plausible distance apart - a model whose landmarks were
 * registered - and from the geometry otherwise. */
#include "sc_surface.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct sc_surface {
    ap_surface ap;
    uint8_t *kind, *region; /* [ntris] owned */
};

uint8_t sc_ap_kind(int part)
{
    if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH)
        return (uint8_t)(AP_KIND_TOOTH0 + (part - HM_PART_TOOTH0));
    switch (part) {
    case HM_PART_FACE: return AP_KIND_FACE;
    case HM_PART_HEAD_NECK: return AP_KIND_HEAD_NECK;
    case HM_PART_GUMS_TONGUE: return AP_KIND_GUMS_TONGUE;
    case HM_PART_EYEBALL_RIGHT: return AP_KIND_EYEBALL_RIGHT;
    case HM_PART_EYEBALL_LEFT: return AP_KIND_EYEBALL_LEFT;
    default: return AP_KIND_OTHER;
    }
}

uint8_t sc_ap_region(unsigned bits)
{
    return (bits & HM_REGION_BEARD) ? (uint8_t)AP_REGION_BEARD : (uint8_t)0;
}

sc_surface *sc_surface_new(const hm_head *h, sp_err *err)
{
    _Static_assert(HM_N_TEETH == AP_N_TEETH, "head and appearance count the same teeth");
    _Static_assert(HM_EYE_RIGHT == 0, "ap_anchors index eyes as hm: [0] the subject's right");
    sc_surface *s = calloc(1, sizeof *s);
    size_t nt = h->ntris > 0 ? (size_t)h->ntris : 0;
    if (s) {
        s->kind = malloc(nt ? nt : 1);
        s->region = malloc(nt ? nt : 1);
    }
    if (!s || !s->kind || !s->region) {
        sc_surface_free(s);
        sp_err_set(err, "appearance surface: out of memory");
        return NULL;
    }
    for (size_t f = 0; f < nt; f++) {
        s->kind[f] = sc_ap_kind(h->tri_part[f]);
        s->region[f] = h->tri_region ? sc_ap_region(h->tri_region[f]) : 0;
    }
    ap_surface *a = &s->ap;
    a->nverts = h->nverts;
    a->uv = h->uv;
    a->tmpl = h->tmpl;
    a->ntris = h->ntris;
    a->tris = h->tris;
    a->tri_kind = s->kind;
    a->tri_label = h->tri_label;
    a->tri_region = s->region;
    const float *l33 = &h->lm3d[3 * 33], *l263 = &h->lm3d[3 * 263];
    float dx = l263[0] - l33[0], dy = l263[1] - l33[1], dz = l263[2] - l33[2];
    float d = sqrtf(dx * dx + dy * dy + dz * dz);
    if (d > 0.06f && d < 0.14f) ap_anchors_from_landmarks(h->lm3d, (const float(*)[3])h->eye_centre, &a->anchors);
    else ap_anchors_from_geometry(a, (const float(*)[3])h->eye_centre, &a->anchors);
    return s;
}

void sc_surface_free(sc_surface *s)
{
    if (!s) return;
    free(s->kind);
    free(s->region);
    free(s);
}

const ap_surface *sc_surface_ap(const sc_surface *s) { return &s->ap; }
