/* write: the files of one sample, from a pl_result.
 *
 * Each function encodes one output and writes it atomically, returning the CRC-32 of the
 * bytes written so the record can list it. The annotation's field names are an interface
 * other tools rely on (docs/dataset.md); change them only by adding. */
#ifndef WRITE_H
#define WRITE_H

#include <stdint.h>

#include "jw.h"
#include "pipeline.h"

/* The annotation JSON of a sample into w (an object). image_name is the image's path
 * relative to the dataset root. */
void wr_annotation(jw *w, const pl_result *res, const rcp_recipe *r, const char *image_name);

/* The RGB image (PNG/JPEG/EXR by extension of path); rgb8 is the display-transformed image
 * (ignored for EXR, which gets the linear frame). */
int wr_image(const char *path, const pl_result *res, const uint8_t *rgb8, int jpeg_quality,
             uint32_t *crc, sp_err *err);

/* The masks EXR: tmpl.X/Y/Z (float, m), label (uint), A (half), and by recipe depth.Z (float,
 * m), N.X/Y/Z (half, camera space), albedo.R/G/B (half), behind_hair.label and
 * behind_hair.tmpl.X/Y/Z (the head surface under the strands, outputs.mask_behind_hair). */
int wr_masks(const char *path, const pl_result *res, const rcp_recipe *r, uint32_t *crc,
             sp_err *err);

/* CRC-32 (zlib) of a whole file. */
int wr_file_crc(const char *path, uint32_t *crc, sp_err *err);

/* Bytes to a file atomically, with their CRC. */
int wr_bytes(const char *path, const void *data, size_t len, uint32_t *crc, sp_err *err);

#endif
