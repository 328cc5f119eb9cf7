/* hr_io: hairstyle files and the Cem Yuksel .hair strand format.
 *
 * Style file (".sph", a safetensors file, so Python opens it with the `safetensors` library):
 *   bytes 0..7   header length N, uint64 little-endian
 *   bytes 8..8+N JSON header, padded with spaces to a multiple of 8:
 *     "coef":    {"dtype": "F32", "shape": [res, res, 18], "data_offsets": [0, 4*res*res*18]}
 *     "density": {"dtype": "F32", "shape": [res, res],     "data_offsets": [.., ..]}
 *     "__metadata__": {"format": "sphear-hair-style", "version": "1",
 *         "basis": "legendre-orthonormal-deg5", "samples": "99 offsets at midpoints",
 *         "frame": "root tbn (t: scalp v gradient, n: surface normal)", "units": "m",
 *         "scalp": "sphear-scalp-v1 (docs/hair.md)", "name": NAME}
 *   then the raw little-endian float32 data. Row-major: coef[j][i][k] is texel (i along u,
 *   j along v), coefficient k = axis*6 + degree, axis order t, b, n (see hr_repr.h).
 *
 * .hair (Cem Yuksel, www.cemyuksel.com/research/hairmodels): a 128-byte header
 *   "HAIR", uint32 strand count, uint32 point count, uint32 flags (bit 0 segments array,
 *   1 points, 2 thickness, 3 transparency, 4 colour), uint32 default segments, float default
 *   thickness, float default transparency, float[3] default colour, char[88] info;
 *   then the arrays present, in that order: uint16 segments per strand, float[3] points,
 *   float thickness, float transparency, float[3] colour (per point). All little-endian.
 *   A strand of s segments has s + 1 points. */
#ifndef HR_IO_H
#define HR_IO_H

#include <stddef.h>
#include <stdint.h>

#include "hr_repr.h"
#include "hr_scalp.h"
#include "sp_err.h"

/* Writes a style file atomically. name may be NULL. */
int hr_style_save(const char *path, const hr_style *s, const char *name, sp_err *err);
/* Reads a style file; out is allocated here, caller frees with hr_style_free. */
int hr_style_load(const char *path, hr_style *out, sp_err *err);

/* Strands as polylines (the .hair contents). Plain struct of arrays; free with hr_polys_free. */
typedef struct hr_polys {
    int nstrands;
    long npoints;
    int *count;       /* nstrands: points per strand */
    long *first;      /* nstrands: index of the strand's first point */
    float *xyz;       /* npoints*3 */
    float *thickness; /* npoints, or NULL */
} hr_polys;

void hr_polys_free(hr_polys *p);

/* Reads a .hair file; out allocated here (free with hr_polys_free). Every failure but memory
 * is bad input (sp_err_input) naming the file. */
int hr_hair_read(const char *path, hr_polys *out, sp_err *err);
/* As hr_hair_read on the file's bytes in memory (name used in messages); data stays the
 * caller's and is not referenced after the call. */
int hr_hair_parse(const char *name, const void *data, size_t len, hr_polys *out, sp_err *err);
/* Writes a .hair file (segments, points and, if non-NULL, thickness arrays), atomically. */
int hr_hair_write(const char *path, const hr_polys *p, const char *info, sp_err *err);

/* How to bring a file's strands into the template head frame (metres):
 * p_m = scale * R p_file + offset, R = identity, or z-up to y-up ((x, y, z) -> (x, z, -y)). */
typedef struct hr_import_opts {
    float scale;        /* metres per file unit (0.01 for centimetres) */
    float offset[3];    /* metres */
    int z_up;           /* 1 if the file's up axis is +z */
    int res;            /* texture resolution (256) */
    int fill_texels;    /* grow filled texels this many texels into empty neighbours (4) */
} hr_import_opts;

void hr_import_opts_default(hr_import_opts *o);

/* Fits polylines (already in the template head frame, metres, roots first) into a style on
 * the scalp s of the template mesh m: each strand is resampled to 100 points by arc length,
 * expressed in its root's TBN frame and fitted; strands sharing a texel are averaged and
 * empty texels near filled ones are filled from their neighbours. Strands whose root is not
 * within max_root_dist_m of the scalp are skipped; *nused (may be NULL) counts the others.
 * out allocated here (hr_style_free). */
int hr_style_from_polys(const hr_polys *p, const hr_scalp *s, const hr_mesh *m, const hr_import_opts *o,
                        float max_root_dist_m, hr_style *out, int *nused, sp_err *err);

/* Reads a .hair file and fits it (hr_hair_read + transform + hr_style_from_polys). */
int hr_hair_import(const char *path, const hr_scalp *s, const hr_mesh *m, const hr_import_opts *o, hr_style *out,
                   int *nused, sp_err *err);

/* Resamples a polyline of n points to HR_NPTS points equally spaced in arc length. */
void hr_resample_polyline(const float *xyz, int n, float out[HR_NPTS * 3]);

#endif
