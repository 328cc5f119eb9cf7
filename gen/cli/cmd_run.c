/* cmd_run: `sphear-gen RECIPE.toml [options]` (render a dataset), `sphear-gen check` (validate
 * a recipe and its input files, print it resolved) and `sphear-gen preview` (a contact sheet
 * with landmarks and segmentation overlaid, for tuning recipes by eye).
 *
 * One parser reads the command line of all three, so an option means the same everywhere:
 * "--opt value" and "--opt=value" are the same, --set may be given any number of times, and
 * an option a command does not take is refused by name. Every check that needs only the
 * command line and the recipe happens before any work starts: options that stand for a
 * recipe key (-n for dataset.count, --seed for dataset.seed) are held to that key's range,
 * and --only must name a sample of the run (exit 2 for all of these). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cmd.h"
#include "dataset.h"
#include "hm.h"
#include "img.h"
#include "pipeline.h"
#include "pipeline_inputs.h"
#include "sp_file.h"
#include "viewer.h"
#include "recipe.h"
#include "rt.h"
#include "sample.h"
#include "sp_labels.h"

/* Which command a command line is for: selects the options it takes and its messages. */
typedef enum arg_cmd { ARGS_RUN, ARGS_PREVIEW, ARGS_CHECK } arg_cmd;

typedef struct run_args {
    const char *recipe;
    const char **sets; /* nsets pointers into argv; the array is malloc'd (free_args) */
    int nsets;
    int doc;           /* check --doc */
    ds_opts o;
} run_args;

static const char preview_usage[] =
    "usage: sphear-gen preview RECIPE.toml [-n N] [-o SHEET.png] [--seed S] [--threads T]\n"
    "                  [--model FILE] [--set key.path=value]...\n"
    "Renders samples 0..N-1 (default 16, at most 1024) into one contact sheet with the\n"
    "segmentation tinted and the landmarks drawn (visible green, hidden red). The recipe's\n"
    "HDRIs are checked first, as by 'sphear-gen check'.\n"
    "Exit codes: 0 ok, 1 runtime failure, 2 bad command line, 3 bad input.\n";

static const char check_usage[] =
    "usage: sphear-gen check RECIPE.toml [--set key.path=value]...\n"
    "       sphear-gen check --doc     (print the recipe reference as Markdown)\n"
    "Validates the recipe and every input file it names (each HDRI is decoded and must hold\n"
    "finite values >= 0), then prints the recipe fully resolved (every key, defaults filled)\n"
    "as TOML.\n"
    "Exit codes: 0 valid, 2 bad command line, 3 invalid recipe or input file (the message\n"
    "names file:line:column, the key path and what was expected, or the bad file).\n";

static const char run_usage[] =
    "usage: sphear-gen RECIPE.toml [-n N] [-o DIR] [--seed S] [--threads T]\n"
    "                  [--shard K/N] [--only I] [--model FILE] [--set key.path=value]...\n"
    "(see sphear-gen --help)\n";

static const char *const cmd_names[] = {"sphear-gen", "sphear-gen preview", "sphear-gen check"};

static void free_args(run_args *a)
{
    free(a->sets);
    a->sets = NULL;
}

/* A whole decimal integer (any sign) into *out; the range is the caller's to check. */
static int parse_i64(const char *who, const char *opt, const char *v, int64_t *out)
{
    char *end;
    errno = 0;
    long long x = v ? strtoll(v, &end, 10) : 0;
    if (!v || !*v || *end || errno) {
        fprintf(stderr, "%s: %s expects an integer, got '%s'\n", who, opt, v ? v : "");
        return -1;
    }
    *out = x;
    return 0;
}

/* An option that stands for a recipe key, checked against the key's range with the recipe's
 * wording: "-n: dataset.count: 0 is outside the valid range [1, 1000000000]". */
static int parse_key_opt(const char *who, const char *opt, const char *v, const char *key, int64_t *out)
{
    sp_err err;
    if (parse_i64(who, opt, v, out)) return -1;
    if (rcp_check_int(key, *out, &err)) {
        fprintf(stderr, "%s: %s: %s%s\n", who, opt, err.msg,
                !strcmp(key, "dataset.count") && *out < 1 ? " (nothing to render)" : "");
        return -1;
    }
    return 0;
}

/* Parses argv[1..] for command cmd. Returns 0 to go on, 1 after printing help (exit 0), or
 * -1 after printing what is wrong (exit 2). */
static int parse_args(int argc, char **argv, arg_cmd cmd, run_args *a)
{
    const char *who = cmd_names[cmd];
    memset(a, 0, sizeof *a);
    a->o.count = -1;
    a->o.only = -1;
    a->sets = calloc((size_t)argc + 1, sizeof *a->sets); /* no cap: at most one --set an argument */
    if (!a->sets) {
        fprintf(stderr, "%s: out of memory\n", who);
        return -1;
    }
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i];
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            fputs(cmd == ARGS_CHECK ? check_usage : cmd == ARGS_PREVIEW ? preview_usage : run_usage, stdout);
            return 1;
        }
        if (!(s[0] == '-' && s[1])) {
            if (a->recipe) {
                fprintf(stderr, "%s: one recipe at a time ('%s' and '%s')\n", who, a->recipe, s);
                return -1;
            }
            a->recipe = s;
            continue;
        }
        /* "--opt=value" is "--opt value" */
        char name[32];
        const char *eq = strncmp(s, "--", 2) ? NULL : strchr(s, '=');
        const char *v;
        int inline_v = eq != NULL;
        if (eq) {
            size_t nl = (size_t)(eq - s) < sizeof name ? (size_t)(eq - s) : sizeof name - 1;
            memcpy(name, s, nl); /* a longer name is no option anyway */
            name[nl] = 0;
            v = eq + 1;
        } else {
            snprintf(name, sizeof name, "%s", s);
            v = i + 1 < argc ? argv[i + 1] : NULL;
        }
        int common = !strcmp(name, "--set");
        int render = !strcmp(name, "-n") || !strcmp(name, "-o") || !strcmp(name, "--seed") ||
                     !strcmp(name, "--threads") || !strcmp(name, "--model");
        int run_only = !strcmp(name, "--only") || !strcmp(name, "--shard");
        int check_only = !strcmp(name, "--doc");
        int known = common || (render && cmd != ARGS_CHECK) || (run_only && cmd == ARGS_RUN) ||
                    (check_only && cmd == ARGS_CHECK);
        if (!known) {
            fprintf(stderr, "%s: unknown option '%s' (see %s --help)\n", who, s,
                    cmd == ARGS_RUN ? "sphear-gen" : who);
            return -1;
        }
        if (check_only) {
            if (inline_v) { fprintf(stderr, "%s: --doc takes no value\n", who); return -1; }
            a->doc = 1;
            continue;
        }
        if (!inline_v) i++;
        int64_t x;
        if (!strcmp(name, "-n")) {
            if (parse_key_opt(who, "-n", v, "dataset.count", &a->o.count)) return -1;
        } else if (!strcmp(name, "--seed")) {
            if (parse_key_opt(who, "--seed", v, "dataset.seed", &a->o.seed)) return -1;
            a->o.have_seed = 1;
        } else if (!strcmp(name, "-o") || !strcmp(name, "--model")) {
            if (!v || !*v) { fprintf(stderr, "%s: %s expects a path\n", who, name); return -1; }
            if (name[1] == 'o') a->o.out_dir = v;
            else a->o.model_path = v;
        } else if (!strcmp(name, "--threads")) {
            if (parse_i64(who, "--threads", v, &x)) return -1;
            if (x < 1 || x > RT_MAX_THREADS) { /* the render pool's limit: never a silent cap */
                fprintf(stderr, "%s: --threads %lld: expected 1..%d (the renderer's thread limit)\n", who,
                        (long long)x, RT_MAX_THREADS);
                return -1;
            }
            a->o.threads = (int)x;
        } else if (!strcmp(name, "--only")) {
            if (parse_i64(who, "--only", v, &a->o.only)) return -1;
            if (a->o.only < 0) {
                fprintf(stderr, "%s: --only %lld: expected a sample index >= 0\n", who, (long long)a->o.only);
                return -1;
            }
        } else if (!strcmp(name, "--shard")) {
            int k, n, used = 0;
            if (!v || sscanf(v, "%d/%d%n", &k, &n, &used) != 2 || v[used] || n < 1 || k < 0 || k >= n) {
                fprintf(stderr, "%s: --shard expects K/N with 0 <= K < N, got '%s'\n", who, v ? v : "");
                return -1;
            }
            a->o.shard_k = k;
            a->o.shard_n = n;
        } else { /* --set */
            if (!v || !strchr(v, '=')) {
                fprintf(stderr, "%s: --set expects key.path=value, got '%s'\n", who, v ? v : "");
                return -1;
            }
            a->sets[a->nsets++] = v;
        }
    }
    if (!a->recipe && !a->doc) {
        fprintf(stderr, "%s: missing RECIPE.toml (see %s --help)\n", who, cmd == ARGS_RUN ? "sphear-gen" : who);
        return -1;
    }
    return 0;
}

/* Parses the command line and loads the recipe: CMD_EXIT_OK with *r set, or the exit code
 * (help printed: -1, to exit 0 without work). */
static int args_and_recipe(int argc, char **argv, arg_cmd cmd, run_args *a, rcp_recipe **r)
{
    *r = NULL;
    int prc = parse_args(argc, argv, cmd, a);
    if (prc) {
        free_args(a);
        return prc > 0 ? -1 : CMD_EXIT_USAGE;
    }
    if (a->doc) {
        free_args(a);
        return CMD_EXIT_OK;
    }
    sp_err err;
    int rc = rcp_load(a->recipe, a->sets, a->nsets, r, &err);
    int folder = rc && a->recipe && sp_path_exists(a->recipe) && !sp_path_exists_file(a->recipe);
    free_args(a);
    if (rc) {
        fprintf(stderr, "%s%s\n", cmd == ARGS_CHECK ? "" : "sphear-gen: ", err.msg);
        if (folder) /* e.g. 'preview out/ds': a dataset is looked at with view */
            fprintf(stderr, "  (a recipe is a .toml file; to look at a dataset folder, use "
                    "'sphear-gen view DIR -o sheet.png')\n");
        return CMD_EXIT_INPUT;
    }
    return CMD_EXIT_OK;
}

int cmd_check(int argc, char **argv)
{
    run_args a;
    rcp_recipe *r;
    int rc = args_and_recipe(argc, argv, ARGS_CHECK, &a, &r);
    if (rc) return rc < 0 ? CMD_EXIT_OK : rc;
    if (a.doc) {
        if (a.recipe) {
            fprintf(stderr, "sphear-gen check: --doc prints the reference; give it no recipe\n");
            return CMD_EXIT_USAGE;
        }
        rcp_schema_markdown(stdout);
        return CMD_EXIT_OK;
    }
    sp_err err;
    if (pl_check_inputs(r, &err)) {
        fprintf(stderr, "%s: %s\n", rcp_path(r), err.msg);
        rcp_free(r);
        return cmd_exit_code(&err);
    }
    char est[512];
    int64_t n = a.o.count >= 0 ? a.o.count : rcp_int(r, "dataset.count");
    ds_estimate(r, n, a.o.threads, est, sizeof est);
    fprintf(stderr, "%s: %s\n", rcp_path(r), est);
    rc = rcp_write_resolved(r, stdout);
    rcp_free(r);
    return rc ? CMD_EXIT_FAIL : CMD_EXIT_OK;
}

int cmd_run(int argc, char **argv)
{
    run_args a;
    rcp_recipe *r;
    int rc = args_and_recipe(argc, argv, ARGS_RUN, &a, &r); /* argv[1] is the recipe */
    if (rc) return rc < 0 ? CMD_EXIT_OK : rc;
    int64_t n = a.o.count >= 0 ? a.o.count : rcp_int(r, "dataset.count");
    const char *nfrom = a.o.count >= 0 ? "-n" : "dataset.count";
    if (a.o.only >= n) {
        fprintf(stderr, "sphear-gen: --only %lld: outside the samples 0..%lld of this run (%s %lld)\n",
                (long long)a.o.only, (long long)(n - 1), nfrom, (long long)n);
        rcp_free(r);
        return CMD_EXIT_USAGE;
    }
    if (a.o.only >= 0 && a.o.shard_n > 1 && a.o.only % a.o.shard_n != a.o.shard_k) {
        fprintf(stderr, "sphear-gen: --only %lld is not in --shard %d/%d (its shard is %lld/%d)\n",
                (long long)a.o.only, a.o.shard_k, a.o.shard_n, (long long)(a.o.only % a.o.shard_n), a.o.shard_n);
        rcp_free(r);
        return CMD_EXIT_USAGE;
    }
    if (a.o.only >= 0 && !strcmp(rcp_string(r, "dataset.layout"), "webdataset")) {
        fprintf(stderr, "sphear-gen: --only rebuilds one sample as plain files: use it with "
                        "--set dataset.layout=files\n");
        rcp_free(r);
        return CMD_EXIT_USAGE;
    }
    sp_err err;
    a.o.argc = argc; /* recorded as the command that resumes this shard */
    a.o.argv = argv;
    rc = ds_run(r, &a.o, &err);
    rcp_free(r);
    if (rc) {
        fprintf(stderr, "sphear-gen: %s\n", err.msg);
        return cmd_exit_code(&err);
    }
    return CMD_EXIT_OK;
}

/* ---- preview --------------------------------------------------------------------------- */


int cmd_preview(int argc, char **argv)
{
    run_args a;
    rcp_recipe *r;
    int prc = args_and_recipe(argc, argv, ARGS_PREVIEW, &a, &r);
    if (prc) return prc < 0 ? CMD_EXIT_OK : prc;
    int64_t n = a.o.count >= 0 ? a.o.count : 16;
    if (n > 1024) {
        fprintf(stderr, "sphear-gen preview: -n %lld: a contact sheet holds at most 1024 samples\n", (long long)n);
        rcp_free(r);
        return CMD_EXIT_USAGE;
    }
    const char *out = a.o.out_dir ? a.o.out_dir : "preview.png";
    sp_err err;
    char model_path[4096];
    hm_model *m = NULL;
    pl_pipeline *pl = NULL;
    smp_sample s;
    int have_s = 0, rc = CMD_EXIT_FAIL;
    uint8_t *sheet = NULL, *tile = NULL;
    if (pl_check_inputs(r, &err) || /* a broken HDRI is bad input (3), found before any render */
        ds_find_model(a.o.model_path, model_path, sizeof model_path, &err) ||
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
    int tty = isatty(STDERR_FILENO); /* a log gets no carriage returns */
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
            vw_label_colour(l, c);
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
        if (tty) fprintf(stderr, "\rpreview %lld/%lld", (long long)(i + 1), (long long)n);
    }
    if (tty) fputc('\n', stderr);
    if (img_write_u8(out, (int)sw, rows * h, 3, sheet, 0, &err)) goto done;
    fprintf(stderr, "preview: wrote %s (%d x %d samples)\n", out, cols, rows);
    rc = CMD_EXIT_OK;
done:
    if (rc) {
        fprintf(stderr, "sphear-gen preview: %s\n", err.msg);
        rc = cmd_exit_code(&err);
    }
    free(sheet);
    free(tile);
    if (have_s) smp_free(&s);
    pl_free(pl);
    hm_model_free(m);
    rcp_free(r);
    return rc;
}
