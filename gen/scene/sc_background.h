/* sc_background: the backdrops composited behind a head rendered with a transparent background
 * (background.mode "image" and "texture"; "hdri_blur" is sc_env_composite_blur): a random crop
 * of a user photo, or a procedural texture of two colours.
 *
 * Images: any file img_read_float reads. 8-bit-style formats (.png, .jpg, .jpeg, .tif, .tiff)
 * hold sRGB-encoded values and are linearised; .exr and .hdr are linear already. Grey or
 * grey+alpha are replicated to RGB (alpha is ignored). A photo larger than SC_BG_MAX_SIDE on
 * its longer side is box-reduced by an integer factor at load, so a cached photo stays below
 * 2048 x 2048 x 12 bytes (48 MiB) whatever the camera it came from.
 * The crop (sc_bg_crop): the largest rectangle of the output's aspect inside the image, shrunk
 * by 1/zoom, placed by pos in [0,1]^2 over the free range; sampled bilinearly.
 * Textures (sc_bg_texture): value-noise fBm (5 octaves), square stripes, checks, or a linear
 * gradient between two linear RGB colours; `scale` periods across the image height, rotated by
 * angle_deg; the noise lattice is hashed from seed. All are functions of the pixel alone, so a
 * texture is the same at every thread count.
 *
 * Errors: a missing, corrupt, empty or non-finite image is bad input (sp_err kind input)
 * naming the file. Ownership: sc_bg_image and sc_bg_cache are the caller's, freed by their
 * _free; an image returned by sc_bg_cache_get lives until the next get on that cache. */
#ifndef SC_BACKGROUND_H
#define SC_BACKGROUND_H

#include <stddef.h>
#include <stdint.h>

#include "rt.h"
#include "sp_err.h"

#define SC_BG_MAX_SIDE 2048

enum sc_bg_texture_kind { SC_TEX_NOISE, SC_TEX_STRIPES, SC_TEX_CHECKS, SC_TEX_GRADIENT };

typedef struct sc_bg_texture {
    int kind;            /* enum sc_bg_texture_kind */
    float color[3], color2[3];
    float scale;         /* periods across the image height (noise: base frequency) */
    float angle_deg;
    uint64_t seed;
} sc_bg_texture;

typedef struct sc_bg_image sc_bg_image;

/* Decodes path to linear RGB (see above). NULL with err on failure. */
sc_bg_image *sc_bg_image_load(const char *path, sp_err *err);
void sc_bg_image_free(sc_bg_image *im);
void sc_bg_image_size(const sc_bg_image *im, int *w, int *h);
/* Decodes and validates path as sc_bg_image_load would, keeping nothing. */
int sc_bg_image_check(const char *path, sp_err *err);

/* The crop of an iw x ih image for an ow x oh output: rect = x, y, width, height in image pixels. */
void sc_bg_crop(int iw, int ih, int ow, int oh, double zoom, const double pos[2], double rect[4]);

/* Fills out[3*w*h] with the crop of im (sc_bg_crop), bilinear. */
void sc_bg_fill_image(const sc_bg_image *im, double zoom, const double pos[2], float *out, int w, int h);
/* Fills out[3*w*h] with the texture. */
void sc_bg_fill_texture(const sc_bg_texture *t, float *out, int w, int h);

/* Adds bg[3*w*h] behind a frame rendered with a transparent background: rgb += (1 - alpha) bg. */
void sc_bg_composite(rt_frame *f, const float *bg);

/* The last background image decoded, by path (a run draws photos at random; decoding one is a
 * few ms, a render is seconds, so one entry is enough and bounds memory). */
typedef struct sc_bg_cache sc_bg_cache;
sc_bg_cache *sc_bg_cache_new(void);
void sc_bg_cache_free(sc_bg_cache *c);
const sc_bg_image *sc_bg_cache_get(sc_bg_cache *c, const char *path, sp_err *err);

#endif
