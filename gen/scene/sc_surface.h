/* sc_surface: an evaluated head (model/head) seen as an appearance surface (model/appearance).
 *
 * Appearance knows nothing of the head model: its surface names triangles by ap_kind and
 * ap_region. This is the one place that joins the two: it checks that the head's part and region
 * numbering is appearance's (at compile time), so the head's arrays are passed through as they
 * are, and it picks the anatomical anchors (from the landmarks when they look registered, else
 * from the geometry). Evaluate the head at neutral parameters (hm_params_neutral), so that its
 * landmarks and eye centres are in template coordinates.
 *
 * Ownership: the surface borrows the head's uv, tmpl, tris, tri_part, tri_label and tri_region
 * arrays; keep the head alive (and unevaluated) while the surface is used. */
#ifndef SC_SURFACE_H
#define SC_SURFACE_H

#include "ap.h"
#include "hm.h"

void sc_ap_surface(const hm_head *head, ap_surface *out);

/* The anchors alone (what sc_ap_surface puts into out->anchors). */
void sc_ap_anchors(const hm_head *head, const ap_surface *surface, ap_anchors *out);

#endif
