/* img: image files and display colour, behind a C interface.
 *
 * OpenImageIO reads and writes image files of any format it knows (.exr, .hdr, .png, .jpg,
 * .tif ...); OpenColorIO turns scene-linear Rec.709 into display-referred 8-bit values. Both are
 * C++ libraries, so this header is the whole of what the C code sees: the implementation is the
 * thin C++17 shim image/img_oiio.cpp. Multi-channel AOV EXRs go through image/exr.h (OpenEXR's
 * C core API) instead, which names channels freely and writes uint channels.
 *
 * Colour: OCIO 2.1 ships no built-in config, so img_oiio.cpp builds one in code from OCIO's
 * BuiltinTransforms (no LUT files, no OCIO environment variable is read):
 *   colour space "lin_rec709"  scene-linear Rec.709 primaries, D65 (role scene_linear): the input;
 *   display "sRGB" with views
 *     "srgb"  plain sRGB: Rec.709 -> CIE XYZ D65 -> "DISPLAY - CIE-XYZ-D65_to_sRGB" (the sRGB
 *             piecewise OETF, no tone mapping: 1.0 -> 255, values above 1 clip);
 *     "aces"  ACES 1.0 SDR-video output transform: Rec.709 -> ACES2065-1 (through XYZ D65 with
 *             the builtin AP0 matrix), "ACES-OUTPUT - ACES2065-1_to_CIE-XYZ-D65 - SDR-VIDEO_1.0"
 *             (RRT + ODT, a filmic tone curve), then "DISPLAY - CIE-XYZ-D65_to_sRGB";
 *     "raw"   no transform at all (linear values clamped and quantised; for data images).
 *
 * Thread safety: every function here may be called from any thread; a col_display is
 * immutable after col_display_new and may be shared by threads. */
#ifndef IMG_H
#define IMG_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" { /* base/ headers are C: give them C linkage here */
#endif

#include "sp_err.h"

/* ---- files ---------------------------------------------------------------------------- */

/* Reads the first subimage of any file OpenImageIO reads, all its channels, as interleaved
 * float (w*h*channels values, rows top to bottom). 8/16-bit formats are scaled to [0,1]
 * (no colour conversion: an sRGB PNG comes back as its encoded values, not linearised).
 * On success *data is malloc'd and the caller's responsibility to free() it.
 * A missing, unreadable, truncated or corrupt file is an error naming the file. */
int img_read_float(const char *path, int *w, int *h, int *channels, float **data, sp_err *err);

/* As img_read_float, from a file image in memory: type names the format ("png", "jpg",
 * "jpeg", "exr", "hdr", "tif"). bytes stays the caller's; *data is malloc'd, caller frees. */
int img_decode_float(const char *type, const void *bytes, size_t len, int *w, int *h,
                     int *channels, float **data, sp_err *err);

/* Encodes 8-bit interleaved pixels (channels 1..4: Y, YA, RGB, RGBA; rows top to bottom) as a
 * PNG or JPEG file image in memory; type is "png", "jpg" or "jpeg". jpeg_quality 1..100 is
 * used for JPEG (0 = default 95) and ignored for PNG. JPEG drops alpha (channels 2 and 4 are
 * an error for JPEG). On success *bytes is malloc'd (the caller's responsibility to free())
 * and *len its size. The encoded bytes are decoded back and checked (dimensions, channels;
 * PNG pixels exactly equal) before returning. Bytes are deterministic: no time stamps or
 * software strings, the same pixels give the same bytes. Errors name the format, not a file
 * (there is none). */
int img_encode_u8(const char *type, int w, int h, int channels, const uint8_t *data,
                  int jpeg_quality, void **bytes, size_t *len, sp_err *err);

/* Same for float pixels: "exr" (half precision when half_exr, else float; ZIP; channel names
 * R,G,B,A / Y,A), "hdr" (RGB only; Radiance RGBE) or "tif"/"tiff" (float). Decoded back and
 * checked for dimensions and channels. *bytes malloc'd, caller frees. */
int img_encode_float(const char *type, int w, int h, int channels, const float *data,
                     int half_exr, void **bytes, size_t *len, sp_err *err);

/* img_encode_u8 with the type from path's extension (.png, .jpg/.jpeg; anything else is an
 * error), then sp_file_write_atomic: the file appears complete under its name or not at all
 * (no temporary sibling is left on failure). Every error names path. */
int img_write_u8(const char *path, int w, int h, int channels, const uint8_t *data,
                 int jpeg_quality, sp_err *err);

/* img_encode_float by extension (.exr, .hdr, .tif/.tiff), then written atomically as above. */
int img_write_float(const char *path, int w, int h, int channels, const float *data,
                    int half_exr, sp_err *err);

/* ---- display colour ------------------------------------------------------------------- */

typedef struct col_display col_display;

/* A display transform for a view name: "srgb", "aces" or "raw" (see the top of this file).
 * Builds the OCIO config and caches the CPU processor. Caller frees with col_display_free.
 * An unknown view is an error listing the known ones. */
col_display *col_display_new(const char *view, sp_err *err);
void col_display_free(col_display *d);

/* Names of the known views, NULL-terminated (static storage). */
const char *const *col_display_views(void);

/* Converts npix scene-linear Rec.709 pixels (interleaved RGB floats) to 8-bit display values.
 * With alpha_or_null == NULL, out receives npix*3 bytes (RGB). With an alpha array (npix floats
 * in [0,1]), out receives npix*4 bytes (RGBA): rgb_linear is taken as premultiplied by alpha
 * (what a renderer's coverage-weighted pixels over a transparent background are), is divided
 * by alpha before the display transform (so edges are not darkened) and alpha is written
 * straight, as PNG expects. Quantisation rounds to nearest: q = floor(clamp(v,0,1)*255 + 0.5).
 * NaN and negative inputs give 0. */
void col_display_apply(const col_display *d, const float *rgb_linear, const float *alpha_or_null,
                       int npix, uint8_t *out);

/* As col_display_apply, with an optional dither before quantisation: dither_seed != 0 adds a
 * triangular-pdf noise of +-1 LSB (sum of two uniform +-0.5 LSB values) hashed from
 * (dither_seed, first_index + i), which removes banding in smooth gradients while keeping the
 * mean; the same seed and pixel index always give the same byte. dither_seed == 0 is exactly
 * col_display_apply. first_index lets a caller convert an image in chunks (index of the
 * first pixel of this chunk in the image). */
void col_display_apply_dither(const col_display *d, const float *rgb_linear,
                              const float *alpha_or_null, int npix, uint64_t dither_seed,
                              uint64_t first_index, uint8_t *out);

/* Display value (in [0,1], before quantisation) of one linear RGB triple; for tests. */
void col_display_apply1(const col_display *d, const float rgb_linear[3], float out[3]);

/* The inverse of the view: npix display-referred RGB triples in [0,1] (interleaved) to
 * scene-linear Rec.709 (rgb_linear may equal display). For values the forward transform
 * produces, col_display_apply of the result gives them back (up to float rounding; "aces":
 * OCIO's inverse of the output transform). 0, or -1 with err filled when OCIO has no inverse. */
int col_display_unapply(const col_display *d, const float *display, int npix, float *rgb_linear,
                        sp_err *err);

#ifdef __cplusplus
}
#endif

#endif
