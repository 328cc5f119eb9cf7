/* dataset: a run of the generator - which samples, where they go, in what files.
 *
 * Layout "files" (docs/dataset.md):
 *   OUT/images/000123.png         RGB (or .jpg / .exr), display-transformed
 *   OUT/annotations/000123.json   landmarks, visibility, camera, pose, gaze, params
 *   OUT/masks/000123.exr          template XYZ, label, depth, normals, alpha (outputs.masks)
 *   OUT/records/000123.json       the sample's manifest line: files and their CRC-32
 *   OUT/manifest.jsonl            all records in index order (rebuilt from records/ at the end
 *                                 of every unsharded run and by ds_finalize: a lost manifest is
 *                                 repaired by running again)
 *   OUT/recipe.lock.toml          resolved recipe, engine version, model hash; created once,
 *                                 exclusively, never rewritten
 *   OUT/labels.json               segmentation ids, landmark groups, visibility codes
 *   OUT/coco_keypoints.json       COCO keypoints export (outputs.coco)
 * Layout "webdataset": OUT/shards/shard-000000.tar with dataset.shard_size samples each
 * (members 000123.png/.json/.exr), plus manifest, lock and labels as above.
 *
 * A sample is done when its record exists, names this run's recipe hash and seed, lists the
 * files this run makes for it, and the CRCs of those files match. Records are written last,
 * every file encoded and checked in memory, then written through a temporary name, synced and
 * renamed (sp_file.h), so a killed run resumes where it stopped, a failed write never commits a
 * sample, and after a power loss a record never points at data that is not on disk. A record
 * of another recipe or seed (the lock removed) stops the run with an error. --shard K/N takes indices i with i % N == K (webdataset:
 * shards b with b % N == K), so shards are disjoint and together equal one run. A sharded run
 * (N > 1) writes only its own files (cluster.h: its lock, status and manifest.shard-K-of-N.jsonl)
 * and leaves the dataset-level files (manifest, splits, metadata, card, COCO, viewer) to
 * ds_finalize, so N shards may run at once into one folder, also on NFS. */
#ifndef DATASET_H
#define DATASET_H

#include <stdint.h>
#include <stdio.h>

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
    int argc;               /* the run's command line (argv[0] the program), recorded in   */
    char *const *argv;      /* status/ as the command that resumes the shard; may be NULL */
} ds_opts;

/* Runs the recipe. Returns 0, or -1 with err filled (err names the sample on failures). */
int ds_run(const rcp_recipe *r, const ds_opts *o, sp_err *err);

/* Checks that every sample 0..count-1 of the dataset in dir is complete (record, files, CRCs;
 * the recipe, seed and hash from dir/recipe.lock.toml; count < 0: the -n the runs recorded in
 * status/, else the recipe's dataset.count) and then writes the dataset-level files from the
 * records. Never changes a sample's files. Missing or damaged samples are listed on rep with
 * the commands that make them; then *missing > 0 and nothing is written. Returns 0 (look at
 * *missing), or -1 with err filled. */
int ds_finalize(const char *dir, int64_t count, FILE *rep, int64_t *missing, sp_err *err);

/* A one-line estimate of the run's cost (todo samples) into buf, from the recipe's image size,
 * spp, bounces and hair, calibrated by the bench; returns 1 when a sample is estimated to take
 * over an hour. Printed before every run starts. */
int ds_estimate(const rcp_recipe *r, int64_t todo, int threads, char *buf, size_t n);

/* Finds the model file (sp_model_path: explicit path, $SPHEAR_MODEL, <data root>/assets/...)
 * and checks that it exists: -1 with err (kind input) naming the path and where it came from. */
int ds_find_model(const char *explicit_path, char *out, size_t n, sp_err *err);

#endif
