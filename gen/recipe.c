/* recipe: skeleton (loading and validation land in the next commits). */
#include "recipe.h"

#include <assert.h>
#include <string.h>

struct rcp_recipe { int dummy; };
struct rcp_dist { int dummy; };

int rcp_load(const char *path, const char *const *sets, int nsets, rcp_recipe **out, sp_err *err)
{
    (void)sets; (void)nsets; *out = NULL;
    return sp_err_set(err, "%s: recipes not available yet", path);
}
int rcp_load_string(const char *text, size_t len, const char *name, const char *base_dir,
                    const char *const *sets, int nsets, rcp_recipe **out, sp_err *err)
{
    (void)text; (void)len; (void)base_dir;
    return rcp_load(name, sets, nsets, out, err);
}
int rcp_defaults(rcp_recipe **out, sp_err *err) { return rcp_load("(defaults)", NULL, 0, out, err); }
void rcp_free(rcp_recipe *r) { (void)r; }
int64_t rcp_int(const rcp_recipe *r, const char *key) { (void)r; (void)key; assert(0); return 0; }
double rcp_float(const rcp_recipe *r, const char *key) { (void)r; (void)key; assert(0); return 0; }
int rcp_bool(const rcp_recipe *r, const char *key) { (void)r; (void)key; assert(0); return 0; }
const char *rcp_string(const rcp_recipe *r, const char *key) { (void)r; (void)key; assert(0); return ""; }
const rcp_dist *rcp_dist_get(const rcp_recipe *r, const char *key) { (void)r; (void)key; assert(0); return NULL; }
int rcp_strings_count(const rcp_recipe *r, const char *key) { (void)r; (void)key; return 0; }
const char *rcp_strings_item(const rcp_recipe *r, const char *key, int i) { (void)r; (void)key; (void)i; return ""; }
int rcp_floats(const rcp_recipe *r, const char *key, double *out, int max) { (void)r; (void)key; (void)out; (void)max; return 0; }
int rcp_is_set(const rcp_recipe *r, const char *key) { (void)r; (void)key; return 0; }
const char *rcp_path(const rcp_recipe *r) { (void)r; return ""; }
rcp_dist_kind rcp_dist_kind_of(const rcp_dist *d) { (void)d; return RCP_D_CONST; }
const char *rcp_dist_key(const rcp_dist *d) { (void)d; return ""; }
double rcp_dist_sample(const rcp_dist *d, sp_rng *rng) { (void)d; (void)rng; return 0; }
int rcp_dist_sample_flag(const rcp_dist *d, sp_rng *rng) { (void)d; (void)rng; return 0; }
int rcp_dist_sample_choice(const rcp_dist *d, sp_rng *rng) { (void)d; (void)rng; return 0; }
int rcp_dist_choice_count(const rcp_dist *d) { (void)d; return 0; }
const char *rcp_dist_choice_name(const rcp_dist *d, int i) { (void)d; (void)i; return ""; }
double rcp_dist_mean(const rcp_dist *d) { (void)d; return 0; }
void rcp_dist_support(const rcp_dist *d, double *lo, double *hi) { (void)d; *lo = *hi = 0; }
int rcp_write_resolved(const rcp_recipe *r, FILE *f) { (void)r; (void)f; return -1; }
int rcp_equal(const rcp_recipe *a, const rcp_recipe *b) { (void)a; (void)b; return 0; }
const rcp_key *rcp_schema_find(const char *path)
{
    for (int i = 0; i < rcp_schema_len; i++)
        if (!strcmp(rcp_schema[i].path, path)) return &rcp_schema[i];
    return NULL;
}
void rcp_schema_markdown(FILE *f) { (void)f; }
