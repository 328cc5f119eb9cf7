/* exr: multi-channel EXR files (AOVs, masks) through OpenEXR's C core API.
 *
 * A dataset's masks file holds channels of different types side by side: template coordinates
 * as float, depth as float, normals as half, the segmentation label as uint. OpenImageIO would
 * force one type per file, so these files are written with OpenEXR's C core (OpenEXR/openexr.h):
 * one scanline part, ZIP compression (16-line chunks), channels named freely ("R", "G", "B",
 * "A", "tmpl.X", "label", "depth.Z", ...). EXR stores channels sorted by name; readers look
 * them up by name, so order does not matter. Files are encoded in memory first (exr_encode)
 * and then appear atomically through base/sp_file.h. The data window is (0,0)-(w-1,h-1), rows top to bottom, no subsampling. */
#ifndef EXR_H
#define EXR_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" { /* base/ headers are C: give them C linkage here */
#endif

#include "sp_err.h"

/* Pixel type a channel is stored as in the file. */
typedef enum exr_type {
    EXR_T_UINT = 0,  /* 32-bit unsigned; data is uint32_t */
    EXR_T_HALF = 1,  /* 16-bit float, converted from float data (round to nearest even) */
    EXR_T_FLOAT = 2  /* 32-bit float; data is float */
} exr_type;

/* One channel to write: a planar w*h array of float (for HALF and FLOAT) or uint32_t (UINT). */
typedef struct exr_channel {
    const char *name;
    exr_type type;
    const void *data;
} exr_channel;

/* Encodes nchannels (1..64) planar channels of w x h pixels as an EXR file image in memory,
 * ZIP compressed, through the OpenEXR core's custom write_fn. Names must be non-empty (at most
 * 255 bytes) and distinct; bad arguments are errors, not asserts. The header and chunk table
 * are read back from memory before returning. Deterministic: the same channels give the same
 * bytes. On success *bytes is malloc'd (the caller's responsibility to free()) and *len its
 * size. Errors name no file (there is none). */
int exr_encode(int w, int h, int nchannels, const exr_channel *channels, void **bytes,
               size_t *len, sp_err *err);

/* exr_encode, then sp_file_write_atomic(path): the file is complete under its name or absent
 * (no temporary sibling is left on failure). Every error names path. */
int exr_write(const char *path, int w, int h, int nchannels, const exr_channel *channels,
              sp_err *err);

/* Channel list of a file: *names is a malloc'd array of *n malloc'd strings, types is filled
 * when non-NULL (malloc'd array of *n). Free with exr_free_names(names, n) and free(types). */
int exr_list(const char *path, int *w, int *h, int *n, char ***names, exr_type **types,
             sp_err *err);
void exr_free_names(char **names, int n);

/* Reads one channel by name from the first part of path (scanline or tiled, any compression
 * the core decodes; DWAA/DWAB is an error saying so).
 * *data is a malloc'd w*h array the caller free()s: float for HALF and FLOAT channels (half
 * widened exactly), uint32_t for UINT channels; *type says which the file had.
 * A missing channel is an error listing the channels the file has; a missing, truncated or
 * corrupt file is an error naming it. */
int exr_read(const char *path, const char *channel, int *w, int *h, exr_type *type, void **data,
             sp_err *err);

/* float <-> half (IEEE binary16, round to nearest even; overflow -> inf; NaN kept). */
uint16_t exr_float_to_half(float f);
float exr_half_to_float(uint16_t h);

#ifdef __cplusplus
}
#endif

#endif
