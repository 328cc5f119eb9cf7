/* recipe: TOML documents checked against the schema table, into typed values.
 *
 * A recipe holds one value per schema row (gen/recipe/recipe_schema.c), in row order. Loading starts
 * from every row's default (parsed from its TOML text by the same code as user input), then
 * walks the document: a key path that names a row is converted and checked by the row's kind;
 * a table whose path is a prefix of rows (a section) is walked into; anything else is an
 * unknown key, answered with the nearest key by edit distance. Then the --set overrides are
 * applied the same way, each parsed as a TOML value.
 *
 * Choices made here (documented in docs/recipes.md):
 *  - a normal's mean must lie in the key's range; its samples are clamped to the range;
 *  - a uniform's or truncnormal's bounds must lie inside the key's range (else an error);
 *  - choice weights are finite, non-negative, with at least one positive; omitted means
 *    equal. They are divided by the largest before summing, so weights near the overflow or
 *    subnormal limits draw with the same frequencies as their ratios say;
 *  - dataset.name (a row flagged RCP_F_NAME) is a plain folder name, never a path;
 *  - loading reports every error of the file and of the --set overrides (one line each, each
 *    naming file:line:col or --set), not only the first;
 *  - file paths (lighting.hdri) are resolved to absolute paths at load time, relative to the
 *    recipe's directory (to the current directory for --set), and must exist.
 *
 * Sampling draws only from the caller's sp_rng, and the same amount (two uniforms) per call
 * for every kind, so changing one key's distribution never shifts another key's values. */
#define _XOPEN_SOURCE 700 /* realpath */
#include "recipe.h"

#include <assert.h>
#include <ctype.h>
#include <inttypes.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"
#include "sp_paths.h"
#include "toml.h"

#define RCP_MAX_FLOATS 4

struct rcp_dist {
    rcp_dist_kind kind;
    const rcp_key *key;
    double p[4];      /* const: v; uniform: a, b; normal: mu, sigma; trunc: mu, sigma, lo, hi;
                         bernoulli: p */
    double clo, chi;  /* the key's range (normals are clamped to it) */
    int n;            /* choice: number of items */
    double *values;   /* numeric choice */
    char **names;     /* named choice */
    double *weights;  /* as given (NULL: equal weights) */
    double wmax;      /* largest weight (1 for equal weights) */
    double *cdf;      /* cumulative weights / wmax, cdf[n-1] = total of those (>= 1, <= n) */
};

typedef struct rvalue {
    int set; /* 0 default, 1 recipe file, 2 --set */
    int64_t i;
    double f;
    int b;
    char *s;
    rcp_dist d;
    char **list;
    int nlist;
    double vec[RCP_MAX_FLOATS];
} rvalue;

struct rcp_recipe {
    char *path;
    rvalue *v;
};

/* ------------------------------------------------------------------------------------ */
/* Small helpers                                                                         */

static char *xstrdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *r = malloc(n);
    if (r) memcpy(r, s, n);
    return r;
}

static void dist_clear(rcp_dist *d)
{
    if (d->names)
        for (int i = 0; i < d->n; i++) free(d->names[i]);
    free(d->names);
    free(d->values);
    free(d->weights);
    free(d->cdf);
    memset(d, 0, sizeof *d);
}

static void value_clear(rvalue *v)
{
    free(v->s);
    dist_clear(&v->d);
    for (int i = 0; i < v->nlist; i++) free(v->list[i]);
    free(v->list);
    memset(v, 0, sizeof *v);
}

static int row_index(const char *path)
{
    for (int i = 0; i < rcp_schema_len; i++)
        if (!strcmp(rcp_schema[i].path, path)) return i;
    return -1;
}

/* Row of key for a getter that accepts kinds a and b: a key path not in the schema, or a getter
 * of the wrong kind, is a programming error. It aborts with the key's name in every build type
 * (an assert would be compiled out in release builds, which then read r->v[-1]). */
static int row_known(const char *key)
{
    int i = key ? row_index(key) : -1;
    if (i < 0) {
        fprintf(stderr, "sphear-gen: internal error: recipe key '%s' is not in gen/recipe/recipe_schema.c\n",
                key ? key : "(null)");
        abort();
    }
    return i;
}

static int row_checked(const char *key, rcp_kind a, rcp_kind b, rcp_kind c)
{
    int i = row_known(key);
    rcp_kind k = rcp_schema[i].kind;
    if (k != a && k != b && k != c) {
        fprintf(stderr, "sphear-gen: internal error: recipe key '%s' read with a getter of the wrong kind\n", key);
        abort();
    }
    return i;
}

const rcp_key *rcp_schema_find(const char *path)
{
    int i = row_index(path);
    return i < 0 ? NULL : &rcp_schema[i];
}

/* 1 if some row's path starts with "prefix." */
static int is_prefix(const char *prefix)
{
    size_t n = strlen(prefix);
    for (int i = 0; i < rcp_schema_len; i++)
        if (!strncmp(rcp_schema[i].path, prefix, n) && rcp_schema[i].path[n] == '.') return 1;
    return 0;
}

static size_t lev(const char *a, const char *b)
{
    size_t na = strlen(a), nb = strlen(b);
    if (na > 127 || nb > 127) return SIZE_MAX / 2;
    size_t row[128];
    for (size_t j = 0; j <= nb; j++) row[j] = j;
    for (size_t i = 1; i <= na; i++) {
        size_t prev = row[0];
        row[0] = i;
        for (size_t j = 1; j <= nb; j++) {
            size_t cur = row[j];
            size_t sub = prev + (a[i - 1] != b[j - 1]);
            size_t del = row[j] + 1, ins = row[j - 1] + 1;
            row[j] = sub < del ? (sub < ins ? sub : ins) : (del < ins ? del : ins);
            prev = cur;
        }
    }
    return row[nb];
}

static const char *leaf(const char *path)
{
    const char *d = strrchr(path, '.');
    return d ? d + 1 : path;
}

static const char *num(double v, char *buf, size_t n);

int rcp_plain_name(const char *s)
{
    size_t n = strlen(s);
    if (n == 0 || n > 255 || !strcmp(s, ".") || !strcmp(s, "..")) return 0;
    for (size_t i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)s[i]; /* ASCII only: no locale decides what a name is */
        int ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                 ch == '.' || ch == '_' || ch == '-';
        if (!ok) return 0;
    }
    return 1;
}

int rcp_check_int(const char *key, int64_t v, sp_err *err)
{
    const rcp_key *k = &rcp_schema[row_checked(key, RCP_INT, RCP_INT, RCP_INT)];
    char a[32], b[32];
    if ((double)v < k->lo || (double)v > k->hi)
        return sp_err_input(err, "%s: %" PRId64 " is outside the valid range [%s, %s]", key, v,
                            num(k->lo, a, sizeof a), num(k->hi, b, sizeof b));
    return 0;
}

/* Nearest key path (or section name) to path, or NULL if nothing is close. */
static const char *suggest_key(const char *path)
{
    const char *best = NULL;
    size_t bd = SIZE_MAX;
    for (int i = 0; i < rcp_schema_len; i++) {
        size_t d = lev(path, rcp_schema[i].path);
        if (d < bd) { bd = d; best = rcp_schema[i].path; }
    }
    for (int i = 0; i < rcp_sections_len; i++) {
        size_t d = lev(path, rcp_sections[i].name);
        if (d < bd) { bd = d; best = rcp_sections[i].name; }
    }
    size_t lim = strlen(path) / 3;
    if (lim < 2) lim = 2;
    if (bd <= lim) return best;
    /* a forgotten unit suffix: camera.yaw -> camera.yaw_deg */
    size_t pl = strlen(path);
    for (int i = 0; i < rcp_schema_len; i++)
        if (!strncmp(rcp_schema[i].path, path, pl) && rcp_schema[i].path[pl] == '_') return rcp_schema[i].path;
    /* the right key in the wrong section: camera.expression -> head.expression */
    for (int i = 0; i < rcp_schema_len; i++)
        if (!strcmp(leaf(path), leaf(rcp_schema[i].path)) && strchr(path, '.')) return rcp_schema[i].path;
    return NULL;
}

static const char *suggest_name(const char *s, const char *const *allowed)
{
    const char *best = NULL;
    size_t bd = SIZE_MAX;
    for (int i = 0; allowed[i]; i++) {
        size_t d = lev(s, allowed[i]);
        if (d < bd) { bd = d; best = allowed[i]; }
    }
    size_t lim = strlen(s) / 3;
    if (lim < 2) lim = 2;
    return bd <= lim ? best : NULL;
}

static int in_list(const char *s, const char *const *allowed)
{
    for (int i = 0; allowed[i]; i++)
        if (!strcmp(s, allowed[i])) return 1;
    return 0;
}

/* "a", "b", "c" into buf. */
static const char *list_text(const char *const *allowed, char *buf, size_t n)
{
    size_t o = 0;
    buf[0] = 0;
    for (int i = 0; allowed[i] && o + 8 < n; i++) {
        int w = snprintf(buf + o, n - o, "%s\"%s\"", i ? ", " : "", allowed[i]);
        if (w < 0 || (size_t)w >= n - o) break;
        o += (size_t)w;
    }
    return buf;
}

/* Shortest round-tripping text of a number, for messages. */
static const char *num(double v, char *buf, size_t n)
{
    if (v == floor(v) && fabs(v) < 1e16) {
        snprintf(buf, n, "%.0f", v);
        return buf;
    }
    for (int prec = 6; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) break;
    }
    return buf;
}

/* ------------------------------------------------------------------------------------ */
/* Error context                                                                         */

/* Every error of one load, one line each, into one sp_err (kind input). Lines that no longer
 * fit are counted and summarised at the end. */
typedef struct errs {
    sp_err *err;
    int n, dropped;
} errs;

#define ERRS_RESERVE 48 /* room kept for the "... and N more errors" line */

static void errs_addv(errs *e, const char *fmt, va_list ap)
{
    char line[SP_ERR_MSG];
    vsnprintf(line, sizeof line, fmt, ap);
    if (e->n++ == 0) {
        sp_err_input(e->err, "%s", line);
        return;
    }
    size_t used = strlen(e->err->msg), ll = strlen(line);
    if (e->dropped || used + 1 + ll + ERRS_RESERVE >= SP_ERR_MSG) {
        e->dropped++;
        return;
    }
    e->err->msg[used] = '\n';
    memcpy(e->err->msg + used + 1, line, ll + 1);
}

static int errs_add(errs *e, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static int errs_add(errs *e, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    errs_addv(e, fmt, ap);
    va_end(ap);
    return -1;
}

static void errs_finish(errs *e)
{
    if (!e->dropped) return;
    size_t used = strlen(e->err->msg);
    snprintf(e->err->msg + used, SP_ERR_MSG - used, "\n... and %d more error%s", e->dropped, e->dropped > 1 ? "s" : "");
}

typedef struct ctx {
    const char *file; /* name for messages */
    int is_set;       /* messages read "--set key: ..." */
    const char *base_dir;
    const tml_doc *doc;
    errs *e;
} ctx;

/* One error at position p of the file (or of a --set override), "file:line:col: key: msg". */
static int vverr_pos(const ctx *c, tml_pos p, const char *key, const char *fmt, va_list ap)
{
    char msg[SP_ERR_MSG];
    vsnprintf(msg, sizeof msg, fmt, ap);
    if (c->is_set) return errs_add(c->e, "--set %s: %s", key, msg);
    return errs_add(c->e, "%s:%d:%d: %s: %s", c->file, p.line, p.col, key, msg);
}

static int verr_pos(const ctx *c, tml_pos p, const char *key, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static int verr_pos(const ctx *c, tml_pos p, const char *key, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vverr_pos(c, p, key, fmt, ap);
    va_end(ap);
    return rc;
}

/* The same at a node of the document (TML_NONE: no position, 0:0). */
static int verr(const ctx *c, tml_node at, const char *key, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static int verr(const ctx *c, tml_node at, const char *key, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vverr_pos(c, at != TML_NONE ? tml_node_pos(c->doc, at) : (tml_pos){0, 0}, key, fmt, ap);
    va_end(ap);
    return rc;
}

static const char *tname(const ctx *c, tml_node n) { return tml_type_name(tml_node_type(c->doc, n)); }

static int is_num(const ctx *c, tml_node n)
{
    tml_type t = tml_node_type(c->doc, n);
    return t == TML_INT || t == TML_FLOAT;
}

/* A number in [lo, hi] (finite). what names it in messages ("value", "uniform bound"). */
static int get_num(const ctx *c, tml_node n, const rcp_key *k, const char *what, double *out)
{
    char a[32], b[32], x[32];
    if (!is_num(c, n)) return verr(c, n, k->path, "expected a number for the %s, found %s", what, tname(c, n));
    double v = tml_number(c->doc, n);
    if (!isfinite(v)) return verr(c, n, k->path, "expected a finite number for the %s, found %s", what, num(v, x, sizeof x));
    if (v < k->lo || v > k->hi)
        return verr(c, n, k->path, "%s %s is outside the valid range [%s, %s]", what, num(v, x, sizeof x),
                    num(k->lo, a, sizeof a), num(k->hi, b, sizeof b));
    *out = v;
    return 0;
}

/* Numbers of an array of exactly n (or any length >= 1 if n == 0) into *out (malloc'd). */
static int get_num_array(const ctx *c, tml_node n, const rcp_key *k, const char *what, int want,
                         int range, double **out, int *count)
{
    if (tml_node_type(c->doc, n) != TML_ARRAY)
        return verr(c, n, k->path, "expected an array of numbers for %s, found %s", what, tname(c, n));
    size_t len = tml_array_len(c->doc, n);
    if (want > 0 && len != (size_t)want)
        return verr(c, n, k->path, "%s needs exactly %d numbers, found %zu", what, want, len);
    if (len == 0) return verr(c, n, k->path, "%s needs at least one item", what);
    if (len > 100000) return verr(c, n, k->path, "%s has too many items (%zu)", what, len);
    double *v = malloc(len * sizeof *v);
    if (!v) return verr(c, n, k->path, "out of memory");
    for (size_t i = 0; i < len; i++) {
        tml_node it = tml_array_item(c->doc, n, i);
        char x[32];
        if (!is_num(c, it)) {
            free(v);
            return verr(c, it, k->path, "expected a number in %s, found %s", what, tname(c, it));
        }
        v[i] = tml_number(c->doc, it);
        if (!isfinite(v[i])) {
            free(v);
            return verr(c, it, k->path, "expected a finite number in %s, found %s", what, num(tml_number(c->doc, it), x, sizeof x));
        }
        if (range && (v[i] < k->lo || v[i] > k->hi)) {
            char a[32], b[32];
            free(v);
            return verr(c, it, k->path, "value %s in %s is outside the valid range [%s, %s]",
                        num(tml_number(c->doc, it), x, sizeof x), what, num(k->lo, a, sizeof a), num(k->hi, b, sizeof b));
        }
    }
    *out = v;
    *count = (int)len;
    return 0;
}

/* A string without embedded NULs. */
static int get_str(const ctx *c, tml_node n, const rcp_key *k, const char *what, const char **out)
{
    if (tml_node_type(c->doc, n) != TML_STRING)
        return verr(c, n, k->path, "expected a string for %s, found %s", what, tname(c, n));
    size_t len;
    const char *s = tml_string(c->doc, n, &len);
    if (strlen(s) != len) return verr(c, n, k->path, "a NUL character is not allowed in %s", what);
    *out = s;
    return 0;
}

/* ------------------------------------------------------------------------------------ */
/* Normal distribution helpers                                                           */

static double phi_pdf(double z) { return 0.3989422804014327 * exp(-0.5 * z * z); }
static double phi_cdf(double z) { return 0.5 * erfc(-z * 0.7071067811865476); }

/* Inverse standard normal CDF: Acklam's rational approximation refined by one Halley step. */
static double phi_inv(double p)
{
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                               1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                               6.680131188771972e+01, -1.328068155288572e+01};
    static const double cc[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    if (p <= 0) return -INFINITY;
    if (p >= 1) return INFINITY;
    double q, x;
    if (p < 0.02425) {
        q = sqrt(-2 * log(p));
        x = (((((cc[0] * q + cc[1]) * q + cc[2]) * q + cc[3]) * q + cc[4]) * q + cc[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    } else if (p <= 1 - 0.02425) {
        q = p - 0.5;
        double r = q * q;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
    } else {
        q = sqrt(-2 * log(1 - p));
        x = -(((((cc[0] * q + cc[1]) * q + cc[2]) * q + cc[3]) * q + cc[4]) * q + cc[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    double e = phi_cdf(x) - p;
    double u = e * 2.5066282746310002 * exp(x * x / 2);
    return x - u / (1 + x * u / 2);
}

/* Probability mass of N(mu, s) in [lo, hi]. */
static double trunc_mass(double mu, double s, double lo, double hi)
{
    double a = (lo - mu) / s, b = (hi - mu) / s;
    if (a > 0) return phi_cdf(-a) - phi_cdf(-b); /* upper tail: use the accurate side */
    return phi_cdf(b) - phi_cdf(a);
}

/* ------------------------------------------------------------------------------------ */
/* Converting one value by its row's kind                                                */

static int set_cdf(const ctx *c, tml_node at, const rcp_key *k, rcp_dist *d)
{
    d->cdf = malloc((size_t)d->n * sizeof *d->cdf);
    if (!d->cdf) return verr(c, at, k->path, "out of memory");
    /* Dividing by the largest weight first keeps every term in [0, 1] and the total in
     * [1, n]: 1e308-sized weights cannot overflow the sum, subnormal ones are not lost to
     * rounding when a uniform is scaled by the total. */
    d->wmax = 1.0;
    if (d->weights) {
        d->wmax = 0;
        for (int i = 0; i < d->n; i++)
            if (d->weights[i] > d->wmax) d->wmax = d->weights[i];
        assert(d->wmax > 0 && isfinite(d->wmax)); /* get_weights checked */
    }
    double t = 0;
    for (int i = 0; i < d->n; i++) {
        t += d->weights ? d->weights[i] / d->wmax : 1.0;
        d->cdf[i] = t;
    }
    return 0;
}

/* { choice = [...], weights = [...] }: reads weights (if wn != TML_NONE) for d->n items. */
static int get_weights(const ctx *c, tml_node wn, const rcp_key *k, rcp_dist *d)
{
    if (wn == TML_NONE) return 0;
    int cnt;
    rcp_key any = *k;
    any.lo = -INFINITY;
    any.hi = INFINITY;
    if (get_num_array(c, wn, &any, "weights", 0, 0, &d->weights, &cnt)) return -1;
    if (cnt != d->n)
        return verr(c, wn, k->path, "weights has %d items but choice has %d (expected the same number)", cnt, d->n);
    int positive = 0;
    for (int i = 0; i < cnt; i++) { /* get_num_array refused NaN and infinities */
        if (d->weights[i] < 0)
            return verr(c, tml_array_item(c->doc, wn, (size_t)i), k->path,
                        "weights must not be negative (item %d is %g)", i + 1, d->weights[i]);
        positive += d->weights[i] > 0;
    }
    if (!positive) return verr(c, wn, k->path, "weights are all zero (expected at least one positive weight)");
    return 0;
}

/* A folder or glob item of a RCP_F_PATHS choice (sp_path_is_pattern, relative to the
 * recipe's folder): its folder part is made absolute, and it must match at least one .exr/.hdr
 * file. Returns 1 if s is no pattern, else 0 with *out set, or -1 (error naming the pattern). */
static int resolve_pattern(const ctx *c, tml_node at, const rcp_key *k, const char *s, char **out)
{
    static const char *const exts[] = {".exr", ".hdr", NULL};
    char joined[PATH_MAX];
    *out = NULL;
    if (s[0] == '/' || !c->base_dir) snprintf(joined, sizeof joined, "%s", s);
    else if (snprintf(joined, sizeof joined, "%s/%s", c->base_dir, s) >= (int)sizeof joined)
        return verr(c, at, k->path, "path too long");
    if (!sp_path_is_pattern(joined)) return 1;
    char **list;
    int cnt;
    sp_err e = {{0}, 0};
    if (sp_glob_files(joined, exts, &list, &cnt, &e)) return verr(c, at, k->path, "\"%s\": %s", s, e.msg);
    sp_glob_free(list, cnt);
    if (!cnt)
        return verr(c, at, k->path, "\"%s\" matches no .exr or .hdr file (looked for %s%s)", s, joined,
                    (s[0] != '/' && c->base_dir) ? "; relative paths are relative to the recipe's folder" : "");
    *out = xstrdup(joined);
    return *out ? 0 : verr(c, at, k->path, "out of memory");
}

/* Resolves a path item of a RCP_F_PATHS choice into an absolute, existing path. */
static int resolve_path(const ctx *c, tml_node at, const rcp_key *k, const char *s, char **out)
{
    size_t n = strlen(s);
    int ext = n > 4 && (!strcmp(s + n - 4, ".exr") || !strcmp(s + n - 4, ".hdr") ||
                        !strcmp(s + n - 4, ".EXR") || !strcmp(s + n - 4, ".HDR"));
    if (resolve_pattern(c, at, k, s, out) != 1) return *out ? 0 : -1; /* a folder or a glob */
    if (!ext)
        return verr(c, at, k->path, "\"%s\" is neither a known name nor a path to an .exr or .hdr file", s);
    char joined[PATH_MAX];
    if (s[0] == '/' || !c->base_dir) snprintf(joined, sizeof joined, "%s", s);
    else if (snprintf(joined, sizeof joined, "%s/%s", c->base_dir, s) >= (int)sizeof joined)
        return verr(c, at, k->path, "path too long");
    char real[PATH_MAX];
    if (!realpath(joined, real))
        return verr(c, at, k->path, "file not found: %s%s", joined,
                    (s[0] != '/' && c->base_dir) ? " (relative paths are relative to the recipe's folder)" : "");
    *out = xstrdup(real);
    return *out ? 0 : verr(c, at, k->path, "out of memory");
}

static int parse_dist(const ctx *c, const rcp_key *k, tml_node n, rcp_dist *d)
{
    char a[32], b[32], x[32], y[32];
    d->key = k;
    d->clo = k->lo;
    d->chi = k->hi;
    tml_type t = tml_node_type(c->doc, n);
    if (t == TML_INT || t == TML_FLOAT) {
        d->kind = RCP_D_CONST;
        return get_num(c, n, k, "value", &d->p[0]);
    }
    if (t != TML_TABLE)
        return verr(c, n, k->path,
                    "expected a number or a distribution ({ uniform = [a, b] }, { normal = [mu, sigma] }, "
                    "{ truncnormal = [mu, sigma, lo, hi] }, { choice = [...] }), found %s",
                    tname(c, n));
    tml_node form = TML_NONE, weights = TML_NONE;
    const char *fname = NULL;
    for (size_t i = 0; i < tml_table_len(c->doc, n); i++) {
        const char *key = tml_table_key(c->doc, n, i, NULL);
        tml_node v = tml_table_value(c->doc, n, i);
        if (!strcmp(key, "weights")) { weights = v; continue; }
        if (strcmp(key, "uniform") && strcmp(key, "normal") && strcmp(key, "truncnormal") && strcmp(key, "choice"))
            return verr_pos(c, tml_table_key_pos(c->doc, n, i), k->path,
                            "unknown distribution '%s' (expected uniform, normal, truncnormal or choice [+ weights])", key);
        if (form != TML_NONE)
            return verr_pos(c, tml_table_key_pos(c->doc, n, i), k->path,
                            "a distribution has one form, found both '%s' and '%s'", fname, key);
        form = v;
        fname = key;
    }
    if (form == TML_NONE)
        return verr(c, n, k->path, "empty distribution (expected one of uniform, normal, truncnormal, choice)");
    if (weights != TML_NONE && strcmp(fname, "choice"))
        return verr(c, weights, k->path, "weights belong to a choice, not to %s", fname);
    if (!strcmp(fname, "choice")) {
        d->kind = RCP_D_CHOICE;
        if (get_num_array(c, form, k, "choice", 0, 1, &d->values, &d->n)) return -1;
        if (get_weights(c, weights, k, d)) return -1;
        return set_cdf(c, form, k, d);
    }
    double *v;
    int cnt;
    int want = !strcmp(fname, "truncnormal") ? 4 : 2;
    if (get_num_array(c, form, k, fname, want, 0, &v, &cnt)) return -1;
    memcpy(d->p, v, (size_t)cnt * sizeof *v);
    free(v);
    if (!strcmp(fname, "uniform")) {
        d->kind = RCP_D_UNIFORM;
        if (d->p[0] > d->p[1])
            return verr(c, form, k->path, "uniform [a, b] needs a <= b, found a = %s > b = %s", num(d->p[0], a, sizeof a),
                        num(d->p[1], b, sizeof b));
        if (d->p[0] < k->lo || d->p[1] > k->hi)
            return verr(c, form, k->path, "uniform support [%s, %s] leaves the valid range [%s, %s]",
                        num(d->p[0], x, sizeof x), num(d->p[1], y, sizeof y), num(k->lo, a, sizeof a), num(k->hi, b, sizeof b));
        return 0;
    }
    if (d->p[1] < 0)
        return verr(c, form, k->path, "%s sigma must be >= 0, found %s", fname, num(d->p[1], a, sizeof a));
    if (!strcmp(fname, "normal")) {
        d->kind = RCP_D_NORMAL;
        if (d->p[0] < k->lo || d->p[0] > k->hi)
            return verr(c, form, k->path, "normal mean %s is outside the valid range [%s, %s] (samples are clamped to it)",
                        num(d->p[0], x, sizeof x), num(k->lo, a, sizeof a), num(k->hi, b, sizeof b));
        return 0;
    }
    d->kind = RCP_D_TRUNCNORMAL;
    if (d->p[2] > d->p[3])
        return verr(c, form, k->path, "truncnormal [mu, sigma, lo, hi] needs lo <= hi, found lo = %s > hi = %s",
                    num(d->p[2], a, sizeof a), num(d->p[3], b, sizeof b));
    if (d->p[2] < k->lo || d->p[3] > k->hi)
        return verr(c, form, k->path, "truncnormal support [%s, %s] leaves the valid range [%s, %s]",
                    num(d->p[2], x, sizeof x), num(d->p[3], y, sizeof y), num(k->lo, a, sizeof a), num(k->hi, b, sizeof b));
    if (d->p[1] == 0 ? (d->p[0] < d->p[2] || d->p[0] > d->p[3]) : trunc_mass(d->p[0], d->p[1], d->p[2], d->p[3]) < 1e-9)
        return verr(c, form, k->path,
                    "truncnormal has (almost) no probability in [%s, %s] for mu = %s, sigma = %s",
                    num(d->p[2], a, sizeof a), num(d->p[3], b, sizeof b), num(d->p[0], x, sizeof x), num(d->p[1], y, sizeof y));
    return 0;
}

/* One name of a RCP_CHOICE / RCP_ENUM row: allowed, or (paths) resolved. Sets *out (malloc'd). */
static int parse_name(const ctx *c, const rcp_key *k, tml_node n, const char *s, char **out)
{
    if (in_list(s, k->allowed)) {
        *out = xstrdup(s);
        return *out ? 0 : verr(c, n, k->path, "out of memory");
    }
    int looks_path = strchr(s, '/') || strchr(s, '.');
    if ((k->flags & RCP_F_PATHS) && looks_path) return resolve_path(c, n, k, s, out);
    char lst[600];
    const char *sug = suggest_name(s, k->allowed);
    char hint[128] = "";
    if (sug) snprintf(hint, sizeof hint, " (did you mean \"%s\"?)", sug);
    return verr(c, n, k->path, "unknown value \"%s\"%s; expected one of %s%s", s, hint,
                list_text(k->allowed, lst, sizeof lst), (k->flags & RCP_F_PATHS) ? ", or a path to an .exr/.hdr file" : "");
}

static int parse_choice(const ctx *c, const rcp_key *k, tml_node n, rcp_dist *d)
{
    d->key = k;
    d->kind = RCP_D_CHOICE;
    tml_type t = tml_node_type(c->doc, n);
    if (t == TML_STRING) {
        const char *s;
        if (get_str(c, n, k, "the value", &s)) return -1;
        d->names = calloc(1, sizeof *d->names);
        if (!d->names) return verr(c, n, k->path, "out of memory");
        d->n = 1;
        if (parse_name(c, k, n, s, &d->names[0])) return -1;
        return set_cdf(c, n, k, d);
    }
    if (t != TML_TABLE)
        return verr(c, n, k->path, "expected a name (string) or { choice = [...], weights = [...] }, found %s", tname(c, n));
    tml_node form = TML_NONE, weights = TML_NONE;
    for (size_t i = 0; i < tml_table_len(c->doc, n); i++) {
        const char *key = tml_table_key(c->doc, n, i, NULL);
        tml_node v = tml_table_value(c->doc, n, i);
        if (!strcmp(key, "choice")) form = v;
        else if (!strcmp(key, "weights")) weights = v;
        else
            return verr_pos(c, tml_table_key_pos(c->doc, n, i), k->path,
                            "unknown key '%s' (a choice of names is { choice = [...], weights = [...] })", key);
    }
    if (form == TML_NONE) return verr(c, n, k->path, "missing 'choice' (expected { choice = [...], weights = [...] })");
    if (tml_node_type(c->doc, form) != TML_ARRAY)
        return verr(c, form, k->path, "expected an array of names for choice, found %s", tname(c, form));
    size_t len = tml_array_len(c->doc, form);
    if (len == 0) return verr(c, form, k->path, "choice needs at least one item");
    if (len > 100000) return verr(c, form, k->path, "choice has too many items (%zu)", len);
    d->names = calloc(len, sizeof *d->names);
    if (!d->names) return verr(c, n, k->path, "out of memory");
    d->n = (int)len;
    for (size_t i = 0; i < len; i++) {
        tml_node it = tml_array_item(c->doc, form, i);
        const char *s;
        if (get_str(c, it, k, "a choice item", &s) || parse_name(c, k, it, s, &d->names[i])) return -1;
    }
    if (get_weights(c, weights, k, d)) return -1;
    return set_cdf(c, form, k, d);
}

static int parse_flag(const ctx *c, const rcp_key *k, tml_node n, rcp_dist *d)
{
    d->key = k;
    d->kind = RCP_D_BERNOULLI;
    d->clo = 0;
    d->chi = 1;
    tml_type t = tml_node_type(c->doc, n);
    if (t == TML_BOOL) {
        d->p[0] = tml_bool(c->doc, n) ? 1.0 : 0.0;
        return 0;
    }
    if (t != TML_TABLE)
        return verr(c, n, k->path, "expected true, false or { bernoulli = p }, found %s", tname(c, n));
    tml_node pn = TML_NONE;
    for (size_t i = 0; i < tml_table_len(c->doc, n); i++) {
        const char *key = tml_table_key(c->doc, n, i, NULL);
        if (strcmp(key, "bernoulli"))
            return verr_pos(c, tml_table_key_pos(c->doc, n, i), k->path,
                            "unknown key '%s' (a probability flag is true, false or { bernoulli = p })", key);
        pn = tml_table_value(c->doc, n, i);
    }
    if (pn == TML_NONE) return verr(c, n, k->path, "missing 'bernoulli' (expected { bernoulli = p })");
    rcp_key pk = *k;
    pk.lo = 0;
    pk.hi = 1;
    return get_num(c, pn, &pk, "probability", &d->p[0]);
}

static int parse_row(const ctx *c, const rcp_key *k, tml_node n, rvalue *v)
{
    char a[32], b[32], x[32];
    tml_type t = tml_node_type(c->doc, n);
    switch (k->kind) {
    case RCP_INT: {
        if (t != TML_INT) return verr(c, n, k->path, "expected an integer, found %s", tname(c, n));
        int64_t i = tml_int(c->doc, n);
        if ((double)i < k->lo || (double)i > k->hi)
            return verr(c, n, k->path, "%" PRId64 " is outside the valid range [%s, %s]", i, num(k->lo, a, sizeof a),
                        num(k->hi, b, sizeof b));
        v->i = i;
        return 0;
    }
    case RCP_FLOAT: return get_num(c, n, k, "value", &v->f);
    case RCP_BOOL:
        if (t != TML_BOOL) return verr(c, n, k->path, "expected true or false, found %s", tname(c, n));
        v->b = tml_bool(c->doc, n);
        return 0;
    case RCP_STRING: {
        const char *s;
        if (get_str(c, n, k, "the value", &s)) return -1;
        if ((k->flags & RCP_F_NAME) && !rcp_plain_name(s))
            return verr(c, n, k->path,
                        "\"%s\" is not a plain folder name (expected letters, digits, '.', '_' or '-', "
                        "at most 255 of them, not \".\" or \"..\")", s);
        v->s = xstrdup(s);
        return v->s ? 0 : verr(c, n, k->path, "out of memory");
    }
    case RCP_ENUM: {
        const char *s;
        if (t != TML_STRING) {
            char lst[600];
            return verr(c, n, k->path, "expected one of %s, found %s", list_text(k->allowed, lst, sizeof lst), tname(c, n));
        }
        if (get_str(c, n, k, "the value", &s)) return -1;
        return parse_name(c, k, n, s, &v->s);
    }
    case RCP_DIST: return parse_dist(c, k, n, &v->d);
    case RCP_CHOICE: return parse_choice(c, k, n, &v->d);
    case RCP_FLAG: return parse_flag(c, k, n, &v->d);
    case RCP_STRINGS: {
        if (t != TML_ARRAY) return verr(c, n, k->path, "expected an array of strings, found %s", tname(c, n));
        size_t len = tml_array_len(c->doc, n);
        if ((double)len < k->lo || (double)len > k->hi)
            return verr(c, n, k->path, "expected between %s and %s strings, found %zu", num(k->lo, a, sizeof a),
                        num(k->hi, b, sizeof b), len);
        v->list = calloc(len ? len : 1, sizeof *v->list);
        if (!v->list) return verr(c, n, k->path, "out of memory");
        for (size_t i = 0; i < len; i++) {
            tml_node it = tml_array_item(c->doc, n, i);
            const char *s;
            if (get_str(c, it, k, "a list item", &s)) return -1;
            char buf[PATH_MAX];
            if ((k->flags & RCP_F_DIRS) && s[0] != '/' && c->base_dir) {
                if (snprintf(buf, sizeof buf, "%s/%s", c->base_dir, s) >= (int)sizeof buf)
                    return verr(c, it, k->path, "path too long");
                s = buf;
            }
            v->list[i] = xstrdup(s);
            if (!v->list[i]) return verr(c, it, k->path, "out of memory");
            v->nlist = (int)i + 1;
        }
        return 0;
    }
    case RCP_FLOATS: {
        double *vals;
        int cnt;
        assert(k->count >= 1 && k->count <= RCP_MAX_FLOATS);
        if (t != TML_ARRAY)
            return verr(c, n, k->path, "expected an array of %d numbers, found %s", k->count, tname(c, n));
        if (get_num_array(c, n, k, "the list", k->count, 1, &vals, &cnt)) return -1;
        memcpy(v->vec, vals, (size_t)cnt * sizeof *vals);
        free(vals);
        (void)x;
        return 0;
    }
    }
    return verr(c, n, k->path, "internal: unknown kind");
}

/* ------------------------------------------------------------------------------------ */
/* Documents, --set, loading                                                             */

/* Replaces the value of row i by what node n says. */
static int assign(const ctx *c, rcp_recipe *r, int i, tml_node n, int how)
{
    rvalue nv;
    memset(&nv, 0, sizeof nv);
    if (parse_row(c, &rcp_schema[i], n, &nv)) {
        value_clear(&nv);
        return -1;
    }
    value_clear(&r->v[i]);
    r->v[i] = nv;
    r->v[i].set = how;
    return 0;
}

static int walk(const ctx *c, rcp_recipe *r, tml_node table, const char *prefix)
{
    int rc = 0; /* every entry is checked, so one load reports all the file's errors */
    for (size_t i = 0; i < tml_table_len(c->doc, table); i++) {
        size_t klen;
        const char *key = tml_table_key(c->doc, table, i, &klen);
        tml_node v = tml_table_value(c->doc, table, i);
        tml_pos kp = tml_table_key_pos(c->doc, table, i);
        char path[256];
        int w = prefix ? snprintf(path, sizeof path, "%s.%s", prefix, key) : snprintf(path, sizeof path, "%s", key);
        int bad = w < 0 || (size_t)w >= sizeof path || strlen(key) != klen || strchr(key, '.') || !klen;
        int row = bad ? -1 : row_index(path);
        if (row >= 0) {
            if (assign(c, r, row, v, 1)) rc = -1;
            continue;
        }
        if (!bad && is_prefix(path)) {
            if (tml_node_type(c->doc, v) != TML_TABLE)
                rc = verr_pos(c, kp, path, "expected a table (the section [%s]), found %s", path, tname(c, v));
            else if (walk(c, r, v, path)) rc = -1;
            continue;
        }
        const char *sug = bad ? NULL : suggest_key(path);
        if (sug) {
            rc = verr_pos(c, kp, bad ? key : path, "unknown key (did you mean '%s'?)", sug);
            continue;
        }
        if (prefix) {
            char keys[700];
            size_t o = 0, pl = strlen(prefix);
            keys[0] = 0;
            for (int k = 0; k < rcp_schema_len && o + 40 < sizeof keys; k++)
                if (!strncmp(rcp_schema[k].path, prefix, pl) && rcp_schema[k].path[pl] == '.') {
                    int ww = snprintf(keys + o, sizeof keys - o, "%s%s", o ? ", " : "", rcp_schema[k].path + pl + 1);
                    if (ww > 0) o += (size_t)ww;
                }
            rc = verr_pos(c, kp, bad ? key : path, "unknown key (the keys of [%s] are: %s)", prefix, keys);
            continue;
        }
        char secs[300];
        size_t o = 0;
        secs[0] = 0;
        for (int k = 0; k < rcp_sections_len; k++) {
            int ww = snprintf(secs + o, sizeof secs - o, "%s%s", k ? ", " : "", rcp_sections[k].name);
            if (ww > 0 && (size_t)ww < sizeof secs - o) o += (size_t)ww;
        }
        rc = verr_pos(c, kp, bad ? key : path, "unknown key (expected one of the sections %s)", secs);
    }
    return rc;
}

static int is_stringy(rcp_kind k) { return k == RCP_STRING || k == RCP_ENUM || k == RCP_CHOICE; }

/* Parses value text as the TOML value of row i ("v = <text>"), assigns it. name/is_set
 * choose the message form. */
static int assign_text(rcp_recipe *r, int i, const char *text, const char *base_dir, int how, errs *e)
{
    const rcp_key *k = &rcp_schema[i];
    size_t tl = strlen(text);
    char *doc_text = malloc(tl + 8);
    if (!doc_text) return errs_add(e, "out of memory");
    memcpy(doc_text, "v = ", 4);
    memcpy(doc_text + 4, text, tl);
    memcpy(doc_text + 4 + tl, "\n", 2);
    tml_doc *doc = NULL;
    sp_err perr;
    int rc = tml_parse(doc_text, tl + 5, "--set", &doc, &perr);
    if (rc == 0 && tml_table_len(doc, tml_root(doc)) != 1) {
        tml_free(doc);
        doc = NULL;
        rc = -1;
        snprintf(perr.msg, sizeof perr.msg, "--set:1:1: expected a single value");
    }
    if (rc && is_stringy(k->kind) && !strpbrk(text, "\"'{}[]=\n\r")) {
        /* a bare word for a string-like key: --set hair.style=curly */
        char *q = malloc(2 * tl + 16);
        if (!q) { free(doc_text); return errs_add(e, "out of memory"); }
        size_t o = 0;
        memcpy(q, "v = \"", 5);
        o = 5;
        for (size_t j = 0; j < tl; j++) {
            if (text[j] == '\\') q[o++] = '\\';
            q[o++] = text[j];
        }
        memcpy(q + o, "\"\n", 3);
        o += 2;
        rc = tml_parse(q, o, "--set", &doc, &perr);
        free(q);
    }
    free(doc_text);
    if (rc) {
        /* drop the parser's "--set:1:C: " position: the text is one value */
        const char *m = perr.msg;
        for (int colons = 0; *m && colons < 3; m++)
            if (*m == ':') colons++;
        while (*m == ' ') m++;
        return errs_add(e, "--set %s: invalid value '%s': %s", k->path, text, m);
    }
    ctx c = {"--set", how == 2, base_dir, doc, e};
    rc = assign(&c, r, i, tml_table_get(doc, tml_root(doc), "v"), how);
    tml_free(doc);
    return rc;
}

static int apply_set(rcp_recipe *r, const char *arg, errs *e)
{
    const char *eq = strchr(arg, '=');
    if (!eq) return errs_add(e, "--set '%s': expected key.path=value", arg);
    char key[256];
    const char *ks = arg, *ke = eq;
    while (ks < ke && (*ks == ' ' || *ks == '\t')) ks++;
    while (ke > ks && (ke[-1] == ' ' || ke[-1] == '\t')) ke--;
    if ((size_t)(ke - ks) >= sizeof key || ke == ks) return errs_add(e, "--set '%s': expected key.path=value", arg);
    memcpy(key, ks, (size_t)(ke - ks));
    key[ke - ks] = 0;
    int i = row_index(key);
    if (i < 0) {
        const char *sug = suggest_key(key);
        if (sug) return errs_add(e, "--set %s: unknown key (did you mean '%s'?)", key, sug);
        return errs_add(e, "--set %s: unknown key (see docs/recipes.md or `sphear-gen check --doc`)", key);
    }
    const char *v = eq + 1;
    while (*v == ' ' || *v == '\t') v++;
    size_t vl = strlen(v);
    while (vl && (v[vl - 1] == ' ' || v[vl - 1] == '\t')) vl--;
    char *val = malloc(vl + 1);
    if (!val) return errs_add(e, "out of memory");
    memcpy(val, v, vl);
    val[vl] = 0;
    int rc = assign_text(r, i, val, NULL, 2, e);
    free(val);
    return rc;
}

/* Is arg ("key.path=value") an override of key? */
static int set_names(const char *arg, const char *key)
{
    while (*arg == ' ' || *arg == '\t') arg++;
    size_t n = strlen(key);
    if (strncmp(arg, key, n)) return 0;
    for (arg += n; *arg == ' ' || *arg == '\t'; arg++) {}
    return *arg == '=';
}

static rcp_recipe *alloc_defaults(sp_err *err)
{
    rcp_recipe *r = calloc(1, sizeof *r);
    if (!r || !(r->v = calloc((size_t)rcp_schema_len, sizeof *r->v))) {
        free(r);
        sp_err_set(err, "out of memory");
        return NULL;
    }
    for (int i = 0; i < rcp_schema_len; i++) {
        errs e = {err, 0, 0};
        if (assign_text(r, i, rcp_schema[i].def, NULL, 0, &e)) {
            err->kind = SP_ERR_RUNTIME; /* a bug of the schema table, not of the user's input */
            sp_err_prefix(err, "internal: default of %s in gen/recipe/recipe_schema.c", rcp_schema[i].path);
            rcp_free(r);
            return NULL;
        }
    }
    return r;
}

int rcp_defaults(rcp_recipe **out, sp_err *err)
{
    *out = alloc_defaults(err);
    if (!*out) return -1;
    (*out)->path = xstrdup("(defaults)");
    return 0;
}

int rcp_load_string(const char *text, size_t len, const char *name, const char *base_dir,
                    const char *const *sets, int nsets, rcp_recipe **out, sp_err *err)
{
    *out = NULL;
    if (!name) name = "(recipe)";
    rcp_recipe *r = alloc_defaults(err);
    if (!r) return -1;
    r->path = xstrdup(name);
    tml_doc *doc;
    if (!r->path) {
        rcp_free(r);
        return sp_err_set(err, "out of memory");
    }
    if (tml_parse(text, len, name, &doc, err)) {
        rcp_free(r);
        return sp_err_mark_input(err);
    }
    errs e = {err, 0, 0};
    ctx c = {name, 0, base_dir, doc, &e};
    walk(&c, r, tml_root(doc), NULL);
    tml_free(doc);
    int set_hdri = 0, set_source = 0;
    for (int i = 0; i < nsets; i++) {
        apply_set(r, sets[i], &e);
        set_hdri |= set_names(sets[i], "lighting.hdri");
        set_source |= set_names(sets[i], "lighting.source");
    }
    /* --set lighting.hdri makes the HDRI every sample's light (a recipe may mix it with sky and
     * studio light), unless lighting.source is set too; the lock records the result */
    if (set_hdri && !set_source) apply_set(r, "lighting.source=\"hdri\"", &e);
    /* keys that depend on others: COCO keypoints annotate images with landmarks */
    if (!e.n && rcp_bool(r, "outputs.coco") && (!rcp_bool(r, "outputs.rgb") || !rcp_bool(r, "outputs.landmarks")))
        errs_add(&e, "%s: outputs.coco: needs outputs.rgb and outputs.landmarks (COCO keypoints annotate "
                 "images with landmarks)", name);
    errs_finish(&e);
    if (e.n) {
        rcp_free(r);
        return -1;
    }
    *out = r;
    return 0;
}

int rcp_load(const char *path, const char *const *sets, int nsets, rcp_recipe **out, sp_err *err)
{
    char *text;
    size_t len;
    *out = NULL;
    if (sp_file_read_all(path, &text, &len, err)) return -1;
    char dir[PATH_MAX];
    const char *slash = strrchr(path, '/');
    char rel[PATH_MAX];
    if (slash) snprintf(rel, sizeof rel, "%.*s", (int)(slash - path), path);
    else snprintf(rel, sizeof rel, ".");
    if (!rel[0]) snprintf(rel, sizeof rel, "/");
    if (!realpath(rel, dir)) snprintf(dir, sizeof dir, "%s", rel);
    int rc = rcp_load_string(text, len, path, dir, sets, nsets, out, err);
    free(text);
    return rc;
}

void rcp_free(rcp_recipe *r)
{
    if (!r) return;
    if (r->v)
        for (int i = 0; i < rcp_schema_len; i++) value_clear(&r->v[i]);
    free(r->v);
    free(r->path);
    free(r);
}

/* ------------------------------------------------------------------------------------ */
/* Getters                                                                               */

static const rvalue *get(const rcp_recipe *r, const char *key, rcp_kind kind)
{
    return &r->v[row_checked(key, kind, kind, kind)];
}

int64_t rcp_int(const rcp_recipe *r, const char *key) { return get(r, key, RCP_INT)->i; }
double rcp_float(const rcp_recipe *r, const char *key) { return get(r, key, RCP_FLOAT)->f; }
int rcp_bool(const rcp_recipe *r, const char *key) { return get(r, key, RCP_BOOL)->b; }

const char *rcp_string(const rcp_recipe *r, const char *key)
{
    return r->v[row_checked(key, RCP_STRING, RCP_ENUM, RCP_ENUM)].s;
}

const rcp_dist *rcp_dist_get(const rcp_recipe *r, const char *key)
{
    return &r->v[row_checked(key, RCP_DIST, RCP_CHOICE, RCP_FLAG)].d;
}

int rcp_strings_count(const rcp_recipe *r, const char *key) { return get(r, key, RCP_STRINGS)->nlist; }

const char *rcp_strings_item(const rcp_recipe *r, const char *key, int i)
{
    const rvalue *v = get(r, key, RCP_STRINGS);
    if (i < 0 || i >= v->nlist) {
        fprintf(stderr, "sphear-gen: internal error: %s item %d of %d\n", key, i, v->nlist);
        abort();
    }
    return v->list[i];
}

int rcp_floats(const rcp_recipe *r, const char *key, double *out, int max)
{
    int row = row_checked(key, RCP_FLOATS, RCP_FLOATS, RCP_FLOATS);
    const rvalue *v = &r->v[row];
    int n = rcp_schema[row].count;
    for (int i = 0; i < n && i < max; i++) out[i] = v->vec[i];
    return n;
}

int rcp_is_set(const rcp_recipe *r, const char *key)
{
    return r->v[row_known(key)].set != 0;
}

const char *rcp_path(const rcp_recipe *r) { return r->path; }

/* ------------------------------------------------------------------------------------ */
/* Distributions                                                                         */

rcp_dist_kind rcp_dist_kind_of(const rcp_dist *d) { return d->kind; }
const char *rcp_dist_key(const rcp_dist *d) { return d->key->path; }

/* Every sampling call draws exactly two 53-bit uniforms, whatever the distribution (a
 * constant too), so changing one key's distribution never shifts the values of keys drawn
 * after it from the same stream. */
typedef struct draw {
    double u1, u2;
} draw;

static draw take(sp_rng *rng)
{
    draw w;
    w.u1 = sp_rng_d01(rng);
    w.u2 = sp_rng_d01(rng);
    return w;
}

static int choice_index(const rcp_dist *d, double u01)
{
    double u = u01 * d->cdf[d->n - 1];
    int lo = 0, hi = d->n - 1;
    while (lo < hi) { /* first i with cdf[i] > u */
        int mid = (lo + hi) / 2;
        if (d->cdf[mid] > u) hi = mid;
        else lo = mid + 1;
    }
    while (lo > 0 && d->weights && d->weights[lo] == 0) lo--; /* never pick a zero weight */
    while (d->weights && d->weights[lo] == 0 && lo + 1 < d->n) lo++;
    return lo;
}

static double sample_trunc(double mu, double s, double lo, double hi, double u)
{
    if (s == 0) return mu < lo ? lo : mu > hi ? hi : mu;
    int mirror = lo > mu; /* sample the lower tail, where the CDF is accurate */
    if (mirror) {
        double t = 2 * mu - hi;
        hi = 2 * mu - lo;
        lo = t;
    }
    double A = phi_cdf((lo - mu) / s), B = phi_cdf((hi - mu) / s);
    double x = mu + s * phi_inv(A + (B - A) * u);
    if (!(x >= lo)) x = lo;
    if (!(x <= hi)) x = hi;
    return mirror ? 2 * mu - x : x;
}

double rcp_dist_sample(const rcp_dist *d, sp_rng *rng)
{
    draw w = take(rng);
    switch (d->kind) {
    case RCP_D_CONST: return d->p[0];
    case RCP_D_UNIFORM: {
        double x = d->p[0] + (d->p[1] - d->p[0]) * w.u1;
        return x > d->p[1] ? d->p[1] : x;
    }
    case RCP_D_NORMAL: { /* Box-Muller */
        double z = sqrt(-2.0 * log(1.0 - w.u1)) * cos(6.283185307179586 * w.u2);
        double x = d->p[0] + d->p[1] * z;
        return x < d->clo ? d->clo : x > d->chi ? d->chi : x;
    }
    case RCP_D_TRUNCNORMAL: return sample_trunc(d->p[0], d->p[1], d->p[2], d->p[3], w.u1);
    case RCP_D_CHOICE:
        assert(d->values && "rcp_dist_sample on a choice of names: use rcp_dist_sample_choice");
        return d->values[choice_index(d, w.u1)];
    case RCP_D_BERNOULLI: return w.u1 < d->p[0] ? 1.0 : 0.0;
    }
    return 0;
}

int rcp_dist_sample_flag(const rcp_dist *d, sp_rng *rng) { return rcp_dist_sample(d, rng) != 0; }

int rcp_dist_sample_choice(const rcp_dist *d, sp_rng *rng)
{
    assert(d->kind == RCP_D_CHOICE);
    draw w = take(rng);
    return choice_index(d, w.u1);
}

int rcp_dist_choice_count(const rcp_dist *d) { return d->kind == RCP_D_CHOICE ? d->n : 0; }

const char *rcp_dist_choice_name(const rcp_dist *d, int i)
{
    if (!(d->kind == RCP_D_CHOICE && d->names && i >= 0 && i < d->n)) {
        fprintf(stderr, "sphear-gen: internal error: %s: no choice name %d\n", d->key ? d->key->path : "?", i);
        abort();
    }
    return d->names[i];
}

double rcp_dist_mean(const rcp_dist *d)
{
    switch (d->kind) {
    case RCP_D_CONST: return d->p[0];
    case RCP_D_UNIFORM: return 0.5 * (d->p[0] + d->p[1]);
    case RCP_D_NORMAL: {
        double mu = d->p[0], s = d->p[1], lo = d->clo, hi = d->chi;
        if (s == 0) return mu;
        double a = (lo - mu) / s, b = (hi - mu) / s;
        double Fa = isfinite(a) ? phi_cdf(a) : 0, Fb = isfinite(b) ? phi_cdf(b) : 1;
        double fa = isfinite(a) ? phi_pdf(a) : 0, fb = isfinite(b) ? phi_pdf(b) : 0;
        return (isfinite(lo) ? lo * Fa : 0) + (isfinite(hi) ? hi * (1 - Fb) : 0) + mu * (Fb - Fa) + s * (fa - fb);
    }
    case RCP_D_TRUNCNORMAL: {
        double mu = d->p[0], s = d->p[1];
        if (s == 0) return mu < d->p[2] ? d->p[2] : mu > d->p[3] ? d->p[3] : mu;
        double a = (d->p[2] - mu) / s, b = (d->p[3] - mu) / s;
        return mu + s * (phi_pdf(a) - phi_pdf(b)) / trunc_mass(mu, s, d->p[2], d->p[3]);
    }
    case RCP_D_CHOICE: {
        assert(d->values);
        double m = 0;
        for (int i = 0; i < d->n; i++) m += (d->weights ? d->weights[i] / d->wmax : 1.0) * d->values[i];
        return m / d->cdf[d->n - 1];
    }
    case RCP_D_BERNOULLI: return d->p[0];
    }
    return 0;
}

void rcp_dist_support(const rcp_dist *d, double *lo, double *hi)
{
    switch (d->kind) {
    case RCP_D_CONST: *lo = *hi = d->p[0]; return;
    case RCP_D_UNIFORM: *lo = d->p[0]; *hi = d->p[1]; return;
    case RCP_D_NORMAL:
        if (d->p[1] == 0) *lo = *hi = d->p[0];
        else { *lo = d->clo; *hi = d->chi; }
        return;
    case RCP_D_TRUNCNORMAL: *lo = d->p[2]; *hi = d->p[3]; return;
    case RCP_D_CHOICE:
        *lo = INFINITY;
        *hi = -INFINITY;
        for (int i = 0; d->values && i < d->n; i++) {
            if (d->weights && d->weights[i] == 0) continue;
            if (d->values[i] < *lo) *lo = d->values[i];
            if (d->values[i] > *hi) *hi = d->values[i];
        }
        if (!d->values) { *lo = 0; *hi = d->n - 1; }
        return;
    case RCP_D_BERNOULLI: *lo = d->p[0] == 1 ? 1 : 0; *hi = d->p[0] == 0 ? 0 : 1; return;
    }
}

int rcp_hdri_count(const rcp_recipe *r) { return rcp_dist_choice_count(rcp_dist_get(r, "lighting.hdri")); }

const char *rcp_hdri_item(const rcp_recipe *r, int i)
{
    return rcp_dist_choice_name(rcp_dist_get(r, "lighting.hdri"), i);
}

int rcp_hdri_resolve(const rcp_recipe *r, const char *item, char *buf, size_t bufsize, sp_err *err)
{
    const rvalue *sp = get(r, "lighting.search_path", RCP_STRINGS);
    if (sp_find_hdri(item, (const char *const *)sp->list, sp->nlist, buf, bufsize, err))
        return sp_err_prefix(err, "lighting.hdri (searched lighting.search_path)");
    return 0;
}

/* ------------------------------------------------------------------------------------ */
/* Writing and comparing                                                                 */

static void write_floats(FILE *f, const double *v, int n)
{
    fputc('[', f);
    for (int i = 0; i < n; i++) {
        if (i) fputs(", ", f);
        tml_write_float(f, v[i]);
    }
    fputc(']', f);
}

static void write_value(FILE *f, const rcp_key *k, const rvalue *v)
{
    const rcp_dist *d = &v->d;
    switch (k->kind) {
    case RCP_INT: fprintf(f, "%" PRId64, v->i); return;
    case RCP_FLOAT: tml_write_float(f, v->f); return;
    case RCP_BOOL: fputs(v->b ? "true" : "false", f); return;
    case RCP_STRING:
    case RCP_ENUM: tml_write_string(f, v->s, strlen(v->s)); return;
    case RCP_STRINGS:
        fputc('[', f);
        for (int i = 0; i < v->nlist; i++) {
            if (i) fputs(", ", f);
            tml_write_string(f, v->list[i], strlen(v->list[i]));
        }
        fputc(']', f);
        return;
    case RCP_FLOATS: write_floats(f, v->vec, k->count); return;
    case RCP_FLAG:
        if (d->p[0] == 0 || d->p[0] == 1) fputs(d->p[0] == 1 ? "true" : "false", f);
        else {
            fputs("{ bernoulli = ", f);
            tml_write_float(f, d->p[0]);
            fputs(" }", f);
        }
        return;
    case RCP_DIST:
    case RCP_CHOICE: break;
    }
    switch (d->kind) {
    case RCP_D_CONST: tml_write_float(f, d->p[0]); return;
    case RCP_D_UNIFORM: fputs("{ uniform = ", f); write_floats(f, d->p, 2); fputs(" }", f); return;
    case RCP_D_NORMAL: fputs("{ normal = ", f); write_floats(f, d->p, 2); fputs(" }", f); return;
    case RCP_D_TRUNCNORMAL: fputs("{ truncnormal = ", f); write_floats(f, d->p, 4); fputs(" }", f); return;
    case RCP_D_CHOICE:
        if (d->names && d->n == 1 && !d->weights) {
            tml_write_string(f, d->names[0], strlen(d->names[0]));
            return;
        }
        fputs("{ choice = ", f);
        if (d->values) write_floats(f, d->values, d->n);
        else {
            fputc('[', f);
            for (int i = 0; i < d->n; i++) {
                if (i) fputs(", ", f);
                tml_write_string(f, d->names[i], strlen(d->names[i]));
            }
            fputc(']', f);
        }
        if (d->weights) {
            fputs(", weights = ", f);
            write_floats(f, d->weights, d->n);
        }
        fputs(" }", f);
        return;
    case RCP_D_BERNOULLI: return;
    }
}

int rcp_write_resolved(const rcp_recipe *r, FILE *f)
{
    fprintf(f, "# sphear-gen %s resolved recipe: every key, defaults filled in.\n", SPHEAR_VERSION);
    fprintf(f, "# source: %s\n", r->path);
    fputs("# (\"# default\" marks keys the recipe did not set)\n", f);
    for (int s = 0; s < rcp_sections_len; s++) {
        const char *sec = rcp_sections[s].name;
        size_t sl = strlen(sec);
        fprintf(f, "\n[%s] # %s\n", sec, rcp_sections[s].doc);
        for (int i = 0; i < rcp_schema_len; i++) {
            const rcp_key *k = &rcp_schema[i];
            if (strncmp(k->path, sec, sl) || k->path[sl] != '.') continue;
            fprintf(f, "%s = ", k->path + sl + 1);
            write_value(f, k, &r->v[i]);
            fprintf(f, "%s\n", r->v[i].set ? "" : "  # default");
        }
    }
    fflush(f);
    return ferror(f) ? -1 : 0;
}

static int deq(const double *a, const double *b, int n)
{
    if (!a || !b) return a == b;
    for (int i = 0; i < n; i++)
        if (a[i] != b[i]) return 0;
    return 1;
}

static int dist_equal(const rcp_dist *a, const rcp_dist *b)
{
    if (a->kind != b->kind || a->n != b->n) return 0;
    if (!deq(a->p, b->p, 4)) return 0;
    if (a->kind != RCP_D_CHOICE) return 1;
    if (!deq(a->values, b->values, a->n) || !deq(a->weights, b->weights, a->n)) return 0;
    if (!a->names != !b->names) return 0;
    for (int i = 0; a->names && i < a->n; i++)
        if (strcmp(a->names[i], b->names[i])) return 0;
    return 1;
}

int rcp_equal(const rcp_recipe *a, const rcp_recipe *b)
{
    for (int i = 0; i < rcp_schema_len; i++) {
        const rvalue *x = &a->v[i], *y = &b->v[i];
        switch (rcp_schema[i].kind) {
        case RCP_INT: if (x->i != y->i) return 0; break;
        case RCP_FLOAT: if (x->f != y->f) return 0; break;
        case RCP_BOOL: if (x->b != y->b) return 0; break;
        case RCP_STRING:
        case RCP_ENUM: if (strcmp(x->s, y->s)) return 0; break;
        case RCP_DIST:
        case RCP_CHOICE:
        case RCP_FLAG: if (!dist_equal(&x->d, &y->d)) return 0; break;
        case RCP_STRINGS:
            if (x->nlist != y->nlist) return 0;
            for (int k = 0; k < x->nlist; k++)
                if (strcmp(x->list[k], y->list[k])) return 0;
            break;
        case RCP_FLOATS: if (!deq(x->vec, y->vec, rcp_schema[i].count)) return 0; break;
        }
    }
    return 1;
}

/* ------------------------------------------------------------------------------------ */
/* Reference                                                                             */

static void md_cell(FILE *f, const char *s)
{
    for (; *s; s++) {
        if (*s == '|') fputs("\\|", f);
        else fputc(*s, f);
    }
}

void rcp_schema_markdown(FILE *f)
{
    char a[32], b[32], lst[600];
    for (int s = 0; s < rcp_sections_len; s++) {
        const char *sec = rcp_sections[s].name;
        size_t sl = strlen(sec);
        fprintf(f, "### [%s]\n\n%c%s.\n\n", sec, toupper((unsigned char)rcp_sections[s].doc[0]), rcp_sections[s].doc + 1);
        fputs("| key | kind | default | range | meaning |\n|---|---|---|---|---|\n", f);
        for (int i = 0; i < rcp_schema_len; i++) {
            const rcp_key *k = &rcp_schema[i];
            if (strncmp(k->path, sec, sl) || k->path[sl] != '.') continue;
            fprintf(f, "| `%s` | ", k->path);
            const char *range = "";
            char rb[80] = "";
            snprintf(rb, sizeof rb, "[%s, %s]", num(k->lo, a, sizeof a), num(k->hi, b, sizeof b));
            switch (k->kind) {
            case RCP_INT: fputs("integer", f); range = rb; break;
            case RCP_FLOAT: fputs("number", f); range = rb; break;
            case RCP_BOOL: fputs("bool", f); break;
            case RCP_STRING: fputs("string", f); break;
            case RCP_ENUM: fprintf(f, "one of %s", list_text(k->allowed, lst, sizeof lst)); break;
            case RCP_DIST: fputs("distribution", f); range = rb; break;
            case RCP_CHOICE:
                fprintf(f, "choice of %s%s", list_text(k->allowed, lst, sizeof lst),
                        (k->flags & RCP_F_PATHS) ? " or .exr/.hdr paths" : "");
                break;
            case RCP_FLAG: fputs("flag", f); range = "[0, 1]"; break;
            case RCP_STRINGS: fputs("list of strings", f); snprintf(rb, sizeof rb, "%s..%s items", num(k->lo, a, sizeof a), num(k->hi, b, sizeof b)); range = rb; break;
            case RCP_FLOATS: fprintf(f, "%d numbers", k->count); range = rb; break;
            }
            fputs(" | `", f);
            md_cell(f, k->def);
            fputs("` | ", f);
            fputs(range, f);
            fputs(" | ", f);
            md_cell(f, k->doc);
            fputs(" |\n", f);
        }
        fputc('\n', f);
    }
}
