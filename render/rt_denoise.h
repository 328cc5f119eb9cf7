/* rt_denoise: an edge-avoiding a-trous wavelet filter (Dammertz et al. 2010) with per-pixel
 * variance guidance (the spatial part of SVGF, Schied et al. 2017) for the rgb plane of an
 * rt_frame, guided by the frame's own AOVs (albedo, normal, depth, label, variance).
 *
 * Only rgb is changed; alpha, depth, normal, tmpl, albedo, label, variance and samples are read
 * and left as they are. Every pixel is filtered, hair strands included (they carry most of the
 * noise); strands are kept apart from skin by the label (a hard stop), the albedo and normal
 * weights, and the luminance weight scaled by the pixel's own standard deviation. The result
 * depends only on the frame (not on the thread count). */
#ifndef RT_DENOISE_H
#define RT_DENOISE_H

#include "rt.h"

typedef struct rt_dn_params {
    int iterations;     /* a-trous passes, step 1, 2, 4, ... (5: a 61 x 61 footprint) */
    float sigma_color;  /* luminance stop in standard deviations of the (filtered) estimate */
    float normal_power; /* normal weight max(0, n.n')^normal_power */
    float sigma_depth;  /* depth stop: relative depth difference per pixel of distance */
    float sigma_albedo; /* albedo stop: L1 albedo difference */
} rt_dn_params;

/* iterations 5, sigma_color 4, normal_power 4, sigma_depth 0.02, sigma_albedo 0.1 (tuned on
 * tests/render/test_denoise and bench_quality: strict normal and albedo stops leave hair noisy). */
rt_dn_params rt_dn_params_default(void);

/* Denoises f->rgb in place. p may be NULL (defaults). dev may be NULL (one thread); with a
 * device the rows run on its pool (same bytes either way). The frame must come from rt_render
 * (variance filled). Returns 0, or -1 and fills err (bad arguments, out of memory). */
int rt_denoise(rt_frame *f, const rt_dn_params *p, rt_device *dev, sp_err *err);

#endif
