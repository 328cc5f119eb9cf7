/* sample: the parameters of sample i, from (recipe, recipe seed, i) alone.
 *
 * Every distribution key of the recipe schema is drawn from its own stream,
 * sp_rng_make(sample_seed, hash(key path)), where sample_seed = hash(recipe seed, i). So a
 * sample can be rebuilt alone (--only i), shards never interact, and adding a key to the
 * schema does not change the values drawn for the others. The identity vector and a random
 * expression mixture have their own named streams the same way.
 *
 * smp_sample holds one value per schema row (numbers for distributions and flags, an index
 * and a name for choices) plus the derived head parameters, and can be written into the
 * annotation as "params". */
#ifndef SAMPLE_H
#define SAMPLE_H

#include <stdint.h>

#include "hm.h"
#include "jw.h"
#include "recipe.h"

typedef struct smp_sample {
    uint64_t index;
    uint64_t seed;          /* the sample's own seed */
    const rcp_recipe *recipe;
    double *value;          /* [rcp_schema_len]: sampled number, flag (0/1) or choice index */
    unsigned char *drawn;   /* [rcp_schema_len]: 1 for rows that were sampled */
    hm_params head;         /* identity, expression weights, pose, gaze, blink, pupil */
    char expression[32];    /* the preset name ("random" for a mixture) */
} smp_sample;

/* Allocates the per-row arrays for r (which must outlive s). Caller frees with smp_free. */
int smp_init(smp_sample *s, const rcp_recipe *r, sp_err *err);
void smp_free(smp_sample *s);

/* Draws sample index of a run with the given recipe seed. Deterministic. */
int smp_draw(smp_sample *s, uint64_t recipe_seed, uint64_t index, sp_err *err);

/* The sample's own stream for a purpose not in the schema (e.g. "teeth.which", "hair"). */
sp_rng smp_stream(const smp_sample *s, const char *purpose);

/* The seed of identity id of a run (head.identity_pool > 0): what the head's identity is drawn
 * from, and what the dataset's splits are drawn from, so an identity is in one split. */
uint64_t smp_identity_seed(uint64_t recipe_seed, uint64_t id);

/* Values by key path (asserts on keys that are not distributions of the right kind). */
double smp_f(const smp_sample *s, const char *key);
int smp_flag(const smp_sample *s, const char *key);
const char *smp_choice(const smp_sample *s, const char *key);

/* Writes {"key.path": value, ...} of every sampled row, plus "head.identity" (100 numbers)
 * and "head.expression_weights" (53, by ICT name). */
void smp_write_json(const smp_sample *s, jw *w);

#endif
