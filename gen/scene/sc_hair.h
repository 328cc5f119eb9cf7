/* sc_hair: hair strands (model/hair hr_strands) as render curves, and the two rules that make a
 * generated style look like a full head at any image size.
 *
 * - Widening: the styles grow ~20-30k scalp strands, a real head has ~100k; every scalp
 *   strand is widened (at most 4x) to the coverage of a full head.
 * - Level of detail: strands in proportion to the head's area on screen (a 140-pixel face keeps
 *   ~10k scalp strands; at least 2000), each widened so coverage is kept (hr_strands_lod), but
 *   never by more than SC_HAIR_LOD_MAX_WIDEN: at least n / SC_HAIR_LOD_MAX_WIDEN strands stay, so
 *   the scalp reads as a mass and not a sparse mesh of a few wide strands (see sc_hair_lod).
 * - Colour: one HAIR material per melanin bin (log-spaced eumelanin, linear pheomelanin, 1/6
 *   steps), so the strands of one head share a handful of materials while per-strand colour
 *   variation and grey strands survive. There are as many bins as distinct bins occur: none
 *   is merged into another.
 * - Curves: SC_HAIR_BASIS (linear segments between the control points) is what the dataset
 *   renders; Catmull-Rom (through every point) is there for close-ups.
 *
 * Ownership: hr_strands are the caller's; outputs are allocated here and freed as stated. */
#ifndef SC_HAIR_H
#define SC_HAIR_H

#include <stdint.h>

#include "hr_gen.h"
#include "rt.h"
#include "sp_err.h"

#define SC_HAIR_BASIS RT_CURVE_LINEAR
#define SC_HAIR_FULL_HEAD 100000 /* scalp strands of a real head */
#define SC_HAIR_LOD_MAX_WIDEN 2.f /* the level of detail widens the kept strands by at most this */

/* Widens the scalp strands (label SP_LABEL_HAIR) of s in place to full-head coverage; returns
 * the factor applied (1 when there are none or enough). */
float sc_hair_widen(hr_strands *s);

/* The strand budget of the level of detail for a face face_px pixels high on screen. */
long sc_hair_lod_budget(float face_px);

/* dst = the level of detail of src for that face height (hr_strands_lod; dst allocated here,
 * free with hr_strands_free). */
int sc_hair_lod(const hr_strands *src, float face_px, uint64_t seed, hr_strands *dst, sp_err *err);

/* The melanin bins of hs: strand_bin[i] (caller's array of hs->nstrands) receives strand i's
 * bin; *bin_melanin (allocated here, caller frees with free) the eumelanin and pheomelanin
 * concentration of each of the *nbins bins, in order of first use. */
int sc_hair_bins(const hr_strands *hs, int32_t *strand_bin, float **bin_melanin, int *nbins, sp_err *err);

/* Adds hs as one curve set of the given basis (flat ribbons or round tubes), labels per strand,
 * with one HAIR material per melanin bin. Returns the number of hair materials added (>= 0),
 * or -1 with err. */
int sc_add_strands(rt_scene *scene, const hr_strands *hs, int flat, enum rt_curve_basis basis, sp_err *err);

#endif
