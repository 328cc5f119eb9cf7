/* dataset: a run of the generator - which samples, where they go, in what files.
 *
 * Layout "files" (docs/dataset.md):
 *   OUT/images/000123.png         RGB (or .jpg / .exr), display-transformed
 *   OUT/annotations/000123.json   landmarks, visibility, camera, pose, gaze, params
 *   OUT/masks/000123.exr          template XYZ, label, depth, normals, alpha (outputs.masks)
 *   OUT/records/000123.json       the sample's manifest line: files and their CRC-32
 *   OUT/manifest.jsonl            all records in index order (rewritten at the end of a run)
 *   OUT/recipe.lock.toml          resolved recipe, engine version, model hash
 *   OUT/labels.json               segmentation ids, landmark groups, visibility codes
 *   OUT/coco_keypoints.json       COCO keypoints export (outputs.coco)
 * Layout "webdataset": OUT/shards/shard-000000.tar with dataset.shard_size samples each
 * (members 000123.png/.json/.exr), plus manifest, lock and labels as above.
 *
 * A sample is done when its record exists and the CRCs of its files match; records are
 * written last, every file through a temporary name, so a killed run resumes where it stopped
 * and never exposes a half file. --shard K/N takes indices i with i % N == K (webdataset:
 * shards b with b % N == K), so shards are disjoint and together equal one run. */
#ifndef DATASET_H
#define DATASET_H

#include <stdint.h>

#include "recipe.h"
#include "sp_err.h"

typedef struct ds_opts {
    const char *out_dir;    /* NULL: out/<dataset.name> */
    int64_t count;          /* < 0: dataset.count */
    int64_t seed;           /* used when have_seed */
    int have_seed;
    int threads;            /* <= 0: all cores */
    int shard_k, shard_n;   /* shard_n 0 or 1: no sharding */
    int64_t only;           /* >= 0: just this index */
    const char *model_path; /* NULL: $SPHEAR_MODEL or assets/sphear-head.safetensors */
} ds_opts;

/* Runs the recipe. Returns 0, or -1 with err filled (err names the sample on failures). */
int ds_run(const rcp_recipe *r, const ds_opts *o, sp_err *err);

/* Finds the model file: explicit path, $SPHEAR_MODEL, SPHEAR_SOURCE_DIR/assets/... */
int ds_find_model(const char *explicit_path, char *out, size_t n, sp_err *err);

#endif
