/* cmd_run: `sphear-gen RECIPE.toml [options]` (render a dataset) and `sphear-gen preview`
 * (a contact sheet with landmarks and segmentation overlaid, for tuning recipes by eye).
 * Parsing and validation of every option happen before any work starts. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "dataset.h"
#include "hm.h"
#include "img.h"
#include "pipeline.h"
#include "recipe.h"
#include "sample.h"
#include "sp_labels.h"

#define MAX_SETS 256

typedef struct run_args {
    const char *recipe;
    const char *sets[MAX_SETS];
    int nsets;
    ds_opts o;
} run_args;

static int parse_i64(const char *opt, const char *v, int64_t lo, int64_t *out)
{
    char *end;
    errno = 0;
    long long x = v ? strtoll(v, &end, 10) : 0;
    if (!v || !*v || *end || errno || x < lo) {
        fprintf(stderr, "sphear-gen: %s expects an integer >= %lld, got '%s'\n", opt, (long long)lo,
                v ? v : "");
        return -1;
    }
    *out = x;
    return 0;
}

/* Parses argv[first..]: options common to run and preview. */
static int parse_args(int argc, char **argv, int first, run_args *a)
{
    memset(a, 0, sizeof *a);
    a->o.count = -1;
    a->o.only = -1;
    for (int i = first; i < argc; i++) {
        const char *s = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int64_t x;
        if (!strcmp(s, "-n")) {
            if (parse_i64("-n", v, 0, &a->o.count)) return -1;
            i++;
        } else if (!strcmp(s, "-o")) {
            if (!v) { fprintf(stderr, "sphear-gen: -o expects a path\n"); return -1; }
            a->o.out_dir = v;
            i++;
        } else if (!strcmp(s, "--seed")) {
            if (parse_i64("--seed", v, 0, &a->o.seed)) return -1;
            a->o.have_seed = 1;
            i++;
        } else if (!strcmp(s, "--threads")) {
            if (parse_i64("--threads", v, 1, &x)) return -1;
            if (x > 1024) { fprintf(stderr, "sphear-gen: --threads %lld: at most 1024\n", (long long)x); return -1; }
            a->o.threads = (int)x;
            i++;
        } else if (!strcmp(s, "--only")) {
            if (parse_i64("--only", v, 0, &a->o.only)) return -1;
            i++;
        } else if (!strcmp(s, "--model")) {
            if (!v) { fprintf(stderr, "sphear-gen: --model expects a path\n"); return -1; }
            a->o.model_path = v;
            i++;
        } else if (!strcmp(s, "--shard")) {
            int k, n, used = 0;
            if (!v || sscanf(v, "%d/%d%n", &k, &n, &used) != 2 || v[used] || n < 1 || k < 0 || k >= n) {
                fprintf(stderr, "sphear-gen: --shard expects K/N with 0 <= K < N, got '%s'\n", v ? v : "");
                return -1;
            }
            a->o.shard_k = k;
            a->o.shard_n = n;
            i++;
        } else if (!strcmp(s, "--set")) {
            if (!v || !strchr(v, '=')) {
                fprintf(stderr, "sphear-gen: --set expects key.path=value, got '%s'\n", v ? v : "");
                return -1;
            }
            if (a->nsets == MAX_SETS) { fprintf(stderr, "sphear-gen: too many --set\n"); return -1; }
            a->sets[a->nsets++] = v;
            i++;
        } else if (s[0] == '-' && s[1]) {
            fprintf(stderr, "sphear-gen: unknown option '%s' (see sphear-gen --help)\n", s);
            return -1;
        } else if (!a->recipe) {
            a->recipe = s;
        } else {
            fprintf(stderr, "sphear-gen: unexpected argument '%s'\n", s);
            return -1;
        }
    }
    if (!a->recipe) {
        fprintf(stderr, "sphear-gen: missing RECIPE.toml (see sphear-gen --help)\n");
        return -1;
    }
    return 0;
}

int cmd_run(int argc, char **argv)
{
    run_args a;
    if (parse_args(argc, argv, 1, &a)) return CMD_EXIT_USAGE;
    rcp_recipe *r;
    sp_err err;
    if (rcp_load(a.recipe, a.sets, a.nsets, &r, &err)) {
        fprintf(stderr, "sphear-gen: %s\n", err.msg);
        return CMD_EXIT_INPUT;
    }
    int rc = ds_run(r, &a.o, &err);
    rcp_free(r);
    if (rc) {
        fprintf(stderr, "sphear-gen: %s\n", err.msg);
        return err.kind == SP_ERR_INPUT ? CMD_EXIT_INPUT : CMD_EXIT_FAIL;
    }
    return CMD_EXIT_OK;
}

/* ---- preview --------------------------------------------------------------------------- */

static void label_colour(int l, uint8_t c[3])
{
    uint32_t h = (uint32_t)l * 2654435761u;
    c[0] = (uint8_t)(64 + (h >> 8) % 192);
    c[1] = (uint8_t)(64 + (h >> 16) % 192);
    c[2] = (uint8_t)(64 + (h >> 24) % 192);
}

int cmd_preview(int argc, char **argv)
{
    run_args a;
    if (parse_args(argc, argv, 1, &a)) return CMD_EXIT_USAGE;
    int64_t n = a.o.count >= 0 ? a.o.count : 16;
    if (n < 1 || n > 1024) {
        fprintf(stderr, "sphear-gen preview: -n must be in 1..1024\n");
        return CMD_EXIT_USAGE;
    }
    const char *out = a.o.out_dir ? a.o.out_dir : "preview.png";
    rcp_recipe *r;
    sp_err err;
    if (rcp_load(a.recipe, a.sets, a.nsets, &r, &err)) {
        fprintf(stderr, "sphear-gen: %s\n", err.msg);
        return CMD_EXIT_INPUT;
    }
    char model_path[4096];
    hm_model *m = NULL;
    pl_pipeline *pl = NULL;
    smp_sample s;
    int have_s = 0, rc = CMD_EXIT_FAIL;
    uint8_t *sheet = NULL, *tile = NULL;
    if (ds_find_model(a.o.model_path, model_path, sizeof model_path, &err) ||
        hm_model_load(model_path, &m, &err) || !(pl = pl_new(r, m, a.o.threads, &err)) ||
        smp_init(&s, r, &err))
        goto done;
    have_s = 1;
    int w = (int)rcp_int(r, "image.width"), h = (int)rcp_int(r, "image.height");
    int cols = 1;
    while ((int64_t)cols * cols < n) cols++;
    int rows = (int)((n + cols - 1) / cols);
    size_t sw = (size_t)cols * (size_t)w;
    sheet = calloc(sw * (size_t)rows * (size_t)h, 3);
    tile = malloc((size_t)w * (size_t)h * 3);
    if (!sheet || !tile) { sp_err_set(&err, "out of memory"); goto done; }
    uint64_t seed = (uint64_t)(a.o.have_seed ? a.o.seed : rcp_int(r, "dataset.seed"));
    for (int64_t i = 0; i < n; i++) {
        const pl_result *res;
        if (smp_draw(&s, seed, (uint64_t)i, &err) || pl_run(pl, &s, &res, &err)) {
            sp_err_prefix(&err, "sample %lld", (long long)i);
            goto done;
        }
        pl_display(pl, res->frame, 0, tile);
        for (int p = 0; p < w * h; p++) { /* segmentation tint */
            int l = res->frame->label[p];
            if (!l) continue;
            uint8_t c[3];
            label_colour(l, c);
            for (int k = 0; k < 3; k++) tile[3 * p + k] = (uint8_t)((tile[3 * p + k] * 3 + c[k]) / 4);
        }
        for (int k = 0; k < HM_N_LANDMARKS; k++) { /* landmarks: visible green, hidden red */
            int x = (int)res->lm2d[2 * k], y = (int)res->lm2d[2 * k + 1];
            if (res->vis[k] == 3 || x < 0 || y < 0 || x >= w || y >= h) continue;
            uint8_t *px = tile + 3 * ((size_t)y * (size_t)w + (size_t)x);
            px[0] = res->vis[k] ? 255 : 0;
            px[1] = res->vis[k] ? 40 : 255;
            px[2] = k >= 468 ? 255 : 0;
        }
        int tx = (int)(i % cols), ty = (int)(i / cols);
        for (int y = 0; y < h; y++)
            memcpy(sheet + 3 * (((size_t)ty * (size_t)h + (size_t)y) * sw + (size_t)tx * (size_t)w),
                   tile + 3 * (size_t)y * (size_t)w, 3 * (size_t)w);
        fprintf(stderr, "\rpreview %lld/%lld", (long long)(i + 1), (long long)n);
    }
    fputc('\n', stderr);
    if (img_write_u8(out, (int)sw, rows * h, 3, sheet, 0, &err)) goto done;
    fprintf(stderr, "preview: wrote %s (%d x %d samples)\n", out, cols, rows);
    rc = CMD_EXIT_OK;
done:
    if (rc) {
        fprintf(stderr, "sphear-gen preview: %s\n", err.msg);
        if (err.kind == SP_ERR_INPUT) rc = CMD_EXIT_INPUT;
    }
    free(sheet);
    free(tile);
    if (have_s) smp_free(&s);
    pl_free(pl);
    hm_model_free(m);
    rcp_free(r);
    return rc;
}
