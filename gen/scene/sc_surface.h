/* sc_surface: an evaluated head (model/head) seen as an appearance surface (model/appearance).
 *
 * Appearance knows nothing of the head model: its surface names triangles by ap_kind and
 * ap_region. This is the one place that translates the head's parts and regions into those, and
 * that picks the anatomical anchors (from the landmarks when they look registered, else from the
 * geometry). Evaluate the head at neutral parameters (hm_params_neutral), so that its landmarks
 * and eye centres are in template coordinates.
 *
 * Ownership: sc_surface_new gives a surface the caller frees with sc_surface_free. It borrows
 * the head's uv, tmpl, tris and tri_label arrays (keep the head alive while the surface is used)
 * and owns the translated kind and region arrays. */
#ifndef SC_SURFACE_H
#define SC_SURFACE_H

#include <stdint.h>

#include "ap.h"
#include "hm.h"
#include "sp_err.h"

typedef struct sc_surface sc_surface; /* opaque */

/* NULL with err on failure (out of memory). */
sc_surface *sc_surface_new(const hm_head *head, sp_err *err);
void sc_surface_free(sc_surface *s);
/* The surface, valid until sc_surface_free (and while the head lives). */
const ap_surface *sc_surface_ap(const sc_surface *s);

/* The appearance kind of a head part (enum hm_part -> enum ap_kind; AP_KIND_OTHER for the
 * parts appearance does not texture), and the appearance region bits of head region bits. */
uint8_t sc_ap_kind(int hm_part);
uint8_t sc_ap_region(unsigned hm_region_bits);

#endif
