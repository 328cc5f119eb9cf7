/* hr_repr: the SPHEAR strand representation and the hairstyle scalp texture.
 *
 * A strand is HR_NPTS = 100 control points from the root. In the tangent-bitangent-normal
 * frame of its root (t, b, n; see hr_scalp.h for how the frame is built) it is described by
 * its 99 relative offsets o_i = h_{i+1} - h_i. Each axis of the offsets is fitted by a
 * degree-5 Legendre series in s in [-1, 1],
 *     o(s) = sum_{k=0..5} c_k phi_k(s),  phi_k = P_k * sqrt((2k+1)/2)  (ortho-normal on [-1,1]),
 * with offset i = (99/2) * the integral of o(s) over its cell [-1 + 2i/99, -1 + 2(i+1)/99]
 * (close to the midpoint sample o(-1 + (2i+1)/99)), so distances between coefficient vectors
 * are proportional to L2 distances between offset curves. A strand is
 * HR_NCOEF = 18 floats, stored axis-major: [t0..t5, b0..b5, n0..n5], in metres.
 *
 * Evaluation at any k >= 2 points integrates the series exactly: the point at fraction
 * f in [0,1] of the strand is root + (99/2) * integral_{-1}^{-1+2f} o(s) ds, which at k = 100
 * is exactly the running sum of the offsets.
 * So an evaluation matrix W (k x 6) is built once per k and a strand costs 18 k multiply-adds.
 *
 * A hairstyle (hr_style) is a scalp texture: res x res texels, each 18 coefficients plus a
 * density in [0,1] (the probability that a strand grows in that texel; 0 outside the scalp,
 * soft at the hairline). Texel (i, j) covers scalp coordinates u in [i/res, (i+1)/res),
 * v in [j/res, (j+1)/res) (hr_scalp.h defines (u,v) on the head). Resizing the texture by
 * bilinear interpolation of the coefficients is guide-hair interpolation and changes the
 * number of strands (one candidate root per texel). */
#ifndef HR_REPR_H
#define HR_REPR_H

#include "sp_err.h"

#define HR_NPTS 100
#define HR_NOFF 99
#define HR_DEG 5
#define HR_NB 6      /* basis functions per axis */
#define HR_NCOEF 18  /* 3 axes x 6 */

/* phi_k(s), k = 0..HR_DEG, into out[HR_NB]. */
void hr_legendre_basis(double s, double out[HR_NB]);

/* Least-squares fit of 99 offsets (TBN, metres; offs[i*3 + axis]) to 18 coefficients. */
void hr_strand_fit(const float offs[HR_NOFF * 3], float coef[HR_NCOEF]);

/* Convenience: fit 100 points given in TBN coordinates relative to the root (pts[0] is the
 * root; it is not stored, the series describes the shape only). */
void hr_strand_fit_points(const float pts[HR_NPTS * 3], float coef[HR_NCOEF]);

/* Evaluation matrix for k points: w[j*HR_NB + n] for j = 0..k-1 (row 0 is all zeros: the
 * root). w has room for k*HR_NB floats, caller-owned. */
void hr_eval_matrix(int k, float *w);

/* Points of one strand in TBN coordinates relative to its root: out[j*3 + axis], j < k. */
void hr_strand_eval_tbn(const float coef[HR_NCOEF], int k, const float *w, float *out);

/* The scalp texture. Plain struct; create with hr_style_alloc, free with hr_style_free. */
typedef struct hr_style {
    int res;          /* texels per side */
    float *coef;      /* res*res*HR_NCOEF, texel (i,j) at ((j*res)+i)*HR_NCOEF; i along u */
    float *density;   /* res*res in [0,1] */
} hr_style;

/* Zero-filled style of res x res (res in [1, 4096]). Caller frees with hr_style_free. */
int hr_style_alloc(hr_style *s, int res, sp_err *err);
void hr_style_free(hr_style *s);

/* Bilinear sample of coefficients and density at scalp coordinates (u,v) in [0,1]^2, with
 * texel centres at (i+0.5)/res and clamping at the border. coef may be NULL. */
void hr_style_sample(const hr_style *s, float u, float v, float coef[HR_NCOEF], float *density);

/* Resamples src to a new resolution (bilinear, as hr_style_sample). dst is allocated here;
 * caller frees with hr_style_free. */
int hr_style_resize(const hr_style *src, int res, hr_style *dst, sp_err *err);

/* Number of texels whose density is >= threshold (the strand count of a fully grown style
 * at density 1 is the count at threshold 0.5 in expectation when strands are drawn per
 * texel with probability = density; see hr_gen). */
long hr_style_count(const hr_style *s, float threshold);

#endif
