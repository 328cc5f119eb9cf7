/* sc_surface: the adapter from an evaluated head to appearance's surface; see sc_surface.h.
 *
 * Appearance's kinds and region bits are numbered as the head model's parts and regions; the
 * assertions below keep it so, and a head's arrays then need no translation. The anchors come
 * from the MediaPipe landmarks when the outer eye corners (landmarks 33 and 263) sit a plausible
 * distance apart - a model whose landmarks were registered - and from the geometry otherwise. */
#include "sc_surface.h"

#include <math.h>
#include <string.h>

_Static_assert(HM_N_TEETH == AP_N_TEETH, "head and appearance count the same teeth");
_Static_assert(HM_EYE_RIGHT == 0, "ap_anchors index eyes as hm: [0] the subject's right");
_Static_assert((int)AP_KIND_FACE == (int)HM_PART_FACE && (int)AP_KIND_HEAD_NECK == (int)HM_PART_HEAD_NECK &&
               (int)AP_KIND_MOUTH_SOCKET == (int)HM_PART_MOUTH_SOCKET &&
               (int)AP_KIND_EYE_SOCKET_LEFT == (int)HM_PART_EYE_SOCKET_LEFT &&
               (int)AP_KIND_EYE_SOCKET_RIGHT == (int)HM_PART_EYE_SOCKET_RIGHT &&
               (int)AP_KIND_GUMS_TONGUE == (int)HM_PART_GUMS_TONGUE && (int)AP_KIND_TOOTH0 == (int)HM_PART_TOOTH0 &&
               (int)AP_KIND_CORNEA_LEFT == (int)HM_PART_CORNEA_LEFT &&
               (int)AP_KIND_EYEBALL_LEFT == (int)HM_PART_EYEBALL_LEFT &&
               (int)AP_KIND_CORNEA_RIGHT == (int)HM_PART_CORNEA_RIGHT &&
               (int)AP_KIND_EYEBALL_RIGHT == (int)HM_PART_EYEBALL_RIGHT &&
               (int)AP_KIND_LACRIMAL_LEFT == (int)HM_PART_LACRIMAL_LEFT &&
               (int)AP_KIND_LACRIMAL_RIGHT == (int)HM_PART_LACRIMAL_RIGHT &&
               (int)AP_KIND_EYELASHES_LEFT == (int)HM_PART_EYELASHES_LEFT &&
               (int)AP_KIND_EYELASHES_RIGHT == (int)HM_PART_EYELASHES_RIGHT &&
               (int)AP_KIND_COUNT == (int)HM_PART_COUNT,
               "enum ap_kind is numbered as enum hm_part");
_Static_assert((unsigned)AP_REGION_BEARD == (unsigned)HM_REGION_BEARD, "enum ap_region bits are hm_region's");

void sc_ap_anchors(const hm_head *h, const ap_surface *s, ap_anchors *out)
{
    const float *l33 = &h->lm3d[3 * 33], *l263 = &h->lm3d[3 * 263];
    float dx = l263[0] - l33[0], dy = l263[1] - l33[1], dz = l263[2] - l33[2];
    float d = sqrtf(dx * dx + dy * dy + dz * dz);
    if (d > 0.06f && d < 0.14f) ap_anchors_from_landmarks(h->lm3d, (const float(*)[3])h->eye_centre, out);
    else ap_anchors_from_geometry(s, (const float(*)[3])h->eye_centre, out);
}

void sc_ap_surface(const hm_head *h, ap_surface *s)
{
    memset(s, 0, sizeof *s);
    s->nverts = h->nverts;
    s->uv = h->uv;
    s->tmpl = h->tmpl;
    s->ntris = h->ntris;
    s->tris = h->tris;
    s->tri_kind = h->tri_part;
    s->tri_label = h->tri_label;
    s->tri_region = h->tri_region;
    sc_ap_anchors(h, s, &s->anchors);
}
