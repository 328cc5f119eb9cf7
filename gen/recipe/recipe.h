/* recipe: typed, validated TOML recipes with every default filled.
 *
 * A recipe is declarative: every key a generator reads is a row of the schema table in
 * gen/recipe/recipe_schema.c (key path, kind, default, valid range, one-line doc). Loading walks the
 * TOML document against that table: unknown keys ("did you mean ...?"), wrong types, values
 * outside the row's range and impossible distributions are errors naming
 * "file:line:col: key.path: what was expected". `--set key.path=value` overrides go through
 * the same checks and name "--set" instead of a file line.
 *
 * Sampled quantities are distributions (rcp_dist): a constant, uniform, normal, truncated
 * normal, a weighted choice (over numbers or over a fixed set of names) or a probability flag.
 * Sampling draws only from the sp_rng the caller passes, so a sample's parameters depend only
 * on its own stream (see base/sp_rng.h).
 *
 * To add a key: add a row to rcp_schema[] in gen/recipe/recipe_schema.c, and read it with the getter
 * of its kind where the typed sample is drawn (gen/recipe/sample.c). Getters on a key path that
 * is not in the schema, or of the wrong kind, are programming errors: they abort with a message
 * naming the key in every build type. The reference for users is docs/recipes.md
 * (`sphear-gen check --doc` prints it from the same table). */
#ifndef RCP_RECIPE_H
#define RCP_RECIPE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "sp_err.h"
#include "sp_rng.h"

typedef struct rcp_recipe rcp_recipe;
typedef struct rcp_dist rcp_dist;

/* Kinds of schema rows. */
typedef enum rcp_kind {
    RCP_INT,        /* integer in [lo, hi] */
    RCP_FLOAT,      /* number in [lo, hi] */
    RCP_BOOL,       /* true / false */
    RCP_STRING,     /* free string */
    RCP_ENUM,       /* one string of the row's allowed values */
    RCP_DIST,       /* distribution of a float in [lo, hi] */
    RCP_CHOICE,     /* distribution over the row's allowed names (a name, or { choice = [...] }) */
    RCP_FLAG,       /* probability flag: a bool, or { bernoulli = p } */
    RCP_STRINGS,    /* list of strings (or paths) */
    RCP_FLOATS      /* fixed-length list of numbers in [lo, hi] (length = the row's count) */
} rcp_kind;

/* Kinds of distributions. */
typedef enum rcp_dist_kind {
    RCP_D_CONST,       /* value */
    RCP_D_UNIFORM,     /* [a, b] */
    RCP_D_NORMAL,      /* mu, sigma; samples clamped to the key's range */
    RCP_D_TRUNCNORMAL, /* mu, sigma, lo, hi: normal conditioned on [lo, hi] */
    RCP_D_CHOICE,      /* weighted choice over numbers (RCP_DIST) or names (RCP_CHOICE) */
    RCP_D_BERNOULLI    /* p (RCP_FLAG) */
} rcp_dist_kind;

/* Loads path and applies the nsets overrides ("key.path=value", value a TOML value; for
 * string-like keys a bare word is taken as a string). On success *out is the caller's to free
 * with rcp_free. On failure fills err with "file:line:col: key.path: message" (or
 * "--set key.path: message") and returns -1. Every error of the file and of the overrides is
 * reported, one line each (lines that do not fit end in "... and N more errors"); err's kind
 * is SP_ERR_INPUT for anything wrong with the recipe or the overrides. */
int rcp_load(const char *path, const char *const *sets, int nsets, rcp_recipe **out, sp_err *err);
/* The same from text in memory; name stands for the file in messages; relative paths in the
 * recipe are resolved against base_dir (NULL: the current directory). */
int rcp_load_string(const char *text, size_t len, const char *name, const char *base_dir,
                    const char *const *sets, int nsets, rcp_recipe **out, sp_err *err);
/* A recipe of all defaults. */
int rcp_defaults(rcp_recipe **out, sp_err *err);
void rcp_free(rcp_recipe *r);

/* Getters by key path (e.g. "image.width"). */
int64_t rcp_int(const rcp_recipe *r, const char *key);
double rcp_float(const rcp_recipe *r, const char *key);
int rcp_bool(const rcp_recipe *r, const char *key);
/* RCP_STRING and RCP_ENUM; valid while r lives. */
const char *rcp_string(const rcp_recipe *r, const char *key);
/* RCP_DIST, RCP_CHOICE and RCP_FLAG; valid while r lives. */
const rcp_dist *rcp_dist_get(const rcp_recipe *r, const char *key);
/* RCP_STRINGS: count and items (valid while r lives). */
int rcp_strings_count(const rcp_recipe *r, const char *key);
const char *rcp_strings_item(const rcp_recipe *r, const char *key, int i);
/* RCP_FLOATS: copies up to max numbers into out, returns the row's count. */
int rcp_floats(const rcp_recipe *r, const char *key, double *out, int max);
/* 1 if the key was given by the recipe file or a --set, 0 if it is the default. */
int rcp_is_set(const rcp_recipe *r, const char *key);
/* The recipe's path as given to rcp_load (or the name given to rcp_load_string). */
const char *rcp_path(const rcp_recipe *r);

/* Distributions. */
rcp_dist_kind rcp_dist_kind_of(const rcp_dist *d);
/* The key path this distribution belongs to (for messages and labels). */
const char *rcp_dist_key(const rcp_dist *d);
/* A number from d (RCP_DIST rows; for RCP_FLAG rows 1.0 or 0.0). Draws only from rng, and
 * every sampling call below draws exactly the same amount from it (two 53-bit uniforms),
 * whatever the distribution, constants included. */
double rcp_dist_sample(const rcp_dist *d, sp_rng *rng);
/* RCP_FLAG rows (and RCP_DIST rows: nonzero sample): 1 with probability p. */
int rcp_dist_sample_flag(const rcp_dist *d, sp_rng *rng);
/* RCP_CHOICE rows (and numeric choices): index of the chosen item. */
int rcp_dist_sample_choice(const rcp_dist *d, sp_rng *rng);
/* Number of items of a choice; name of item i (RCP_CHOICE rows; for lighting.hdri a bare
 * studio-world name or a path). */
int rcp_dist_choice_count(const rcp_dist *d);
const char *rcp_dist_choice_name(const rcp_dist *d, int i);
/* Expected value (RCP_DIST and RCP_FLAG rows): for labels and for the quick preview. */
double rcp_dist_mean(const rcp_dist *d);
/* Smallest and largest value a sample can take (the key's range clips normals). */
void rcp_dist_support(const rcp_dist *d, double *lo, double *hi);

/* The file of an HDRI choice item (a name or path from rcp_dist_choice_name of lighting.hdri):
 * a path is returned as is; a bare name NAME is NAME.exr in the first folder of
 * lighting.search_path that has it. Writes into buf; errors name the key and the folders. */
int rcp_hdri_resolve(const rcp_recipe *r, const char *item, char *buf, size_t bufsize, sp_err *err);
/* The items of lighting.hdri's choice (names or paths), for checking every file up front. */
int rcp_hdri_count(const rcp_recipe *r);
const char *rcp_hdri_item(const rcp_recipe *r, int i);

/* Writes the fully resolved recipe (every key of the schema, defaults filled) as TOML that
 * rcp_load reads back to an equal recipe. Returns 0, or -1 on a write error. */
int rcp_write_resolved(const rcp_recipe *r, FILE *f);
/* 1 if a and b hold the same values for every key. */
int rcp_equal(const rcp_recipe *a, const rcp_recipe *b);

/* The schema (gen/recipe/recipe_schema.c). */
typedef struct rcp_key {
    const char *path;             /* "section.key" */
    rcp_kind kind;
    const char *def;              /* default as TOML value text, e.g. "{ uniform = [-30, 30] }" */
    double lo, hi;                /* valid range (numbers, distributions, list lengths) */
    const char *const *allowed;   /* NULL-terminated names for RCP_ENUM / RCP_CHOICE */
    int count;                    /* RCP_FLOATS: required length */
    unsigned flags;               /* RCP_F_* */
    const char *doc;              /* one line for users, with the unit */
} rcp_key;

enum {
    RCP_F_PATHS = 1u, /* RCP_CHOICE / RCP_STRINGS: items may also be file paths (.exr/.hdr for
                         choices), which must exist; relative ones resolve from the recipe */
    RCP_F_DIRS = 2u,  /* RCP_STRINGS: items are directories */
    RCP_F_NAME = 4u   /* RCP_STRING: a plain folder name (see rcp_plain_name), never a path */
};

/* 1 if s is a plain folder name: 1..255 ASCII letters, digits, '.', '_' or '-', and not "."
 * or "..". So out/<dataset.name> always stays inside out/. */
int rcp_plain_name(const char *s);

/* Checks v against the range of the integer row key, for a command-line option that stands
 * for that key (-n for dataset.count): 0, or -1 with err (kind input) reading
 * "key: V is outside the valid range [lo, hi]", the recipe file's wording. */
int rcp_check_int(const char *key, int64_t v, sp_err *err);

extern const rcp_key rcp_schema[];
extern const int rcp_schema_len;
/* Section names in order with a line of doc each (for the reference and resolved output). */
typedef struct rcp_section {
    const char *name, *doc;
} rcp_section;
extern const rcp_section rcp_sections[];
extern const int rcp_sections_len;
/* Row for a key path, or NULL. */
const rcp_key *rcp_schema_find(const char *path);
/* Writes the Markdown reference of every key (docs/recipes.md's table part). */
void rcp_schema_markdown(FILE *f);

#endif
