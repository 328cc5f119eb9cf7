/* img_sensor: what a camera does to the light after the lens, as image operations on
 * interleaved scene-linear Rec.709 RGB (generic: no heads, no recipes).
 *
 * A dataset applies them in the order of a camera's processing (gen/pipeline/pipeline_sensor.c):
 *   1. exposure      x * 2^ev                                   (linear, the light collected)
 *   2. noise         Poisson-Gaussian in linear light: x + sqrt(shot max(x, 0) + read^2) z,
 *                    z ~ N(0, 1) hashed from (seed, value index): the Gaussian approximation of
 *                    a photon count of mean x / shot times shot plus read noise of deviation
 *                    read (Foi et al. 2008), variance shot x + read^2; not clamped (negative
 *                    values reach the display transform, which clips them to 0)
 *   3. white balance the camera assumes an illuminant of colour temperature kelvin (sp_cct_rgb,
 *                    luminance 1) whose green is scaled by 2^tint and divides by it, renormalised
 *                    to luminance 1: a grey lit by that illuminant comes out grey; tint > 0 makes
 *                    the image more magenta, < 0 greener
 *   4. response      a per-channel tone curve in linear light, before the display transform:
 *                    "linear" (identity), "contrast" 0.18 (x/0.18)^1.2, "flat" 0.18 (x/0.18)^0.8
 *                    (mid grey 0.18 kept), "filmic" x (1 + x/16) / (1 + x) (extended Reinhard,
 *                    white 4: linear 4 reaches display 1, the shoulder keeps highlights)
 *   5. JPEG          the display-referred 8-bit image compressed and decompressed at a quality,
 *                    brought back to linear by the inverse display transform, so the writer's
 *                    display transform gives the decoded JPEG's bytes again (+- rounding)
 * Every operation is deterministic: same input and seed, same bytes, any thread count. */
#ifndef IMG_SENSOR_H
#define IMG_SENSOR_H

#include <stddef.h>
#include <stdint.h>

#include "img.h"
#include "sp_err.h"

enum img_sn_response {
    IMG_SN_LINEAR = 0,
    IMG_SN_CONTRAST,
    IMG_SN_FLAT,
    IMG_SN_FILMIC,
    IMG_SN_RESPONSE_COUNT
};

/* Names of the curves, NULL-terminated, in enum order (static storage). */
const char *const *img_sensor_responses(void);
/* The curve of a name, or -1. */
int img_sensor_response_find(const char *name);

/* rgb (npix interleaved triples) in place. */
void img_sensor_exposure(float *rgb, size_t npix, float ev);
void img_sensor_noise(float *rgb, size_t npix, float shot, float read, uint64_t seed);
void img_sensor_white_balance(float *rgb, size_t npix, float kelvin, float tint);
void img_sensor_response(float *rgb, size_t npix, int curve);
/* The per-channel gains img_sensor_white_balance multiplies by. */
void img_sensor_wb_gains(float kelvin, float tint, float gain[3]);

/* Scalar curve (for tests and the docs). */
float img_sensor_curve(int curve, float x);

/* JPEG round trip at quality 1..100 through display d: rgb (w*h, linear) is replaced by the
 * linear image whose display transform is the decoded JPEG. 0, or -1 with err filled (no
 * inverse for the view, encoder failure, out of memory; rgb unchanged then). */
int img_sensor_jpeg(const col_display *d, float *rgb, int w, int h, int quality, sp_err *err);

#endif
