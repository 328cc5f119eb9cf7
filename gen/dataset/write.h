/* write: the files of one sample, from a pl_result.
 *
 * Each output is encoded in memory and checked there; the dataset then writes the bytes
 * (sp_file: checked, synced, renamed) or adds them to a shard, with their CRC-32 for the
 * record. Nothing is written under a real name before it is complete. The annotation's field names are an interface
 * other tools rely on (docs/dataset.md); change them only by adding. */
#ifndef WRITE_H
#define WRITE_H

#include <stdint.h>

#include "jw.h"
#include "pipeline.h"

/* The annotation JSON of a sample into w (an object). image_name is the image's path
 * relative to the dataset root, NULL when no image is written (outputs.rgb = false: "image" is
 * null). The output settings are the sample's (outputs.landmarks = false: no landmarks_2d,
 * landmarks_3d, visibility, landmarks_68, visibility_68 or face_box). "params" is the sample's
 * full parameter set (smp_write_json), which smp_from_json reads back. */
void wr_annotation(jw *w, const pl_result *res, const char *image_name);

/* The sample's summary object (head yaw/pitch/roll in degrees as in the annotation's head_pose,
 * Fitzpatrick type, hairstyle, expression, HDRI file name) into w: the record carries it, so the
 * dataset card's histograms need no annotation parsing. */
void wr_summary(jw *w, const pl_result *res);

/* The RGB image encoded in memory, ext "png", "jpg" or "exr" (decoded back and checked by the
 * encoder); rgb8 is the display-transformed image (ignored for EXR, which gets the linear
 * frame). *bytes is malloc'd, the caller's to free. */
int wr_image_encode(const char *ext, const pl_result *res, const uint8_t *rgb8, int jpeg_quality,
                    void **bytes, size_t *len, sp_err *err);

/* The masks EXR in memory: tmpl.X/Y/Z (float, m), label (uint), A (half), and by recipe
 * the sample's outputs Z (float, m: the standard EXR depth channel), N.X/Y/Z (half, camera space), albedo.R/G/B (half), behind_hair.label and
 * behind_hair.tmpl.X/Y/Z (the head surface under the strands, outputs.mask_behind_hair).
 * *bytes is malloc'd, the caller's to free. */
int wr_masks_encode(const pl_result *res, void **bytes, size_t *len, sp_err *err);

/* CRC-32 (zlib) of a whole file. */
int wr_file_crc(const char *path, uint32_t *crc, sp_err *err);

/* Bytes to a file atomically, with their CRC. */
int wr_bytes(const char *path, const void *data, size_t len, uint32_t *crc, sp_err *err);

#endif
