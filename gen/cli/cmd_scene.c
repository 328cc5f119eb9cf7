/* cmd_scene: `sphear-gen scene export RECIPE.toml --only I -o DIR` writes sample I of a recipe
 * as a plain scene (mesh, materials, textures, strands, camera, lighting, render settings) for
 * another renderer, through the pipeline's own evaluate and build-scene stages
 * (pl_export_scene), so the files are the scene the dataset image of that sample was traced
 * from. bench/cycles/ renders such a folder with Blender Cycles.
 *
 * Options mean what they mean for a run (`sphear-gen RECIPE`): --seed is held to dataset.seed's
 * range, --only must name a sample of the recipe's dataset.count (exit 2 otherwise), --set
 * overrides recipe keys. A bad recipe, model or HDRI is bad input (exit 3). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "dataset.h"
#include "hm.h"
#include "pipeline.h"
#include "pipeline_inputs.h"
#include "recipe.h"
#include "rt.h"
#include "sample.h"

static const char scene_usage[] =
    "usage: sphear-gen scene export RECIPE.toml --only I -o DIR [--seed S] [--threads T]\n"
    "                  [--model FILE] [--set key.path=value]...\n"
    "\n"
    "Writes sample I of the recipe as a plain scene for other renderers (format \"sphear-gen\n"
    "scene 1\", see docs/render.md): scene.json (camera K, R, t; HDRI, rotation, exposure, key\n"
    "light; spp, max_depth, size), head.obj + head.mtl (posed mesh with UVs and normals, one\n"
    "group per part), materials.json (our material parameters), textures/*.exr and\n"
    "strands.bin (hair). bench/cycles/render_cycles.py renders it with Blender Cycles.\n"
    "\n"
    "  --only I          the sample, 0 <= I < dataset.count (required)\n"
    "  -o DIR            output folder (required; created if missing)\n"
    "  --seed S          recipe seed (default: dataset.seed)\n"
    "  --threads T       threads for the appearance maps and BVH (default: all cores)\n"
    "  --model FILE      head model (default: $SPHEAR_MODEL or the built one)\n"
    "  --set key=value   override a recipe value (repeatable)\n"
    "\n"
    "Exit codes: 0 ok, 1 runtime failure (a write), 2 bad command line (also --only outside\n"
    "the samples), 3 bad input (recipe, model file, HDRI).\n";

static int parse_int(const char *opt, const char *v, long long *out)
{
    char *end;
    errno = 0;
    long long x = v ? strtoll(v, &end, 10) : 0;
    if (!v || !*v || *end || errno) {
        fprintf(stderr, "sphear-gen scene export: %s expects an integer, got '%s'\n", opt, v ? v : "");
        return -1;
    }
    *out = x;
    return 0;
}

static int scene_export(int argc, char **argv)
{
    const char *recipe = NULL, *out = NULL, *model = NULL;
    const char **sets = calloc((size_t)argc + 1, sizeof *sets);
    int nsets = 0, threads = 0, have_seed = 0;
    long long only = -1, seed = 0;
    if (!sets) { fputs("sphear-gen scene export: out of memory\n", stderr); return CMD_EXIT_FAIL; }
    int rc = CMD_EXIT_USAGE;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(scene_usage, stdout);
            free(sets);
            return CMD_EXIT_OK;
        }
        if (a[0] != '-' || !a[1]) {
            if (recipe) {
                fprintf(stderr, "sphear-gen scene export: one recipe at a time ('%s' and '%s')\n", recipe, a);
                goto usage_fail;
            }
            recipe = a;
            continue;
        }
        char name[32];
        const char *eq = strncmp(a, "--", 2) ? NULL : strchr(a, '=');
        const char *v;
        if (eq) {
            size_t nl = (size_t)(eq - a) < sizeof name ? (size_t)(eq - a) : sizeof name - 1;
            memcpy(name, a, nl);
            name[nl] = 0;
            v = eq + 1;
        } else {
            snprintf(name, sizeof name, "%s", a);
            v = i + 1 < argc ? argv[i + 1] : NULL;
        }
        int known = !strcmp(name, "--only") || !strcmp(name, "-o") || !strcmp(name, "--seed") ||
                    !strcmp(name, "--threads") || !strcmp(name, "--model") || !strcmp(name, "--set");
        if (!known) {
            fprintf(stderr, "sphear-gen scene export: unknown option '%s' (see sphear-gen scene --help)\n", a);
            goto usage_fail;
        }
        if (!eq) i++;
        long long x;
        sp_err err;
        if (!strcmp(name, "--only")) {
            if (parse_int("--only", v, &only)) goto usage_fail;
            if (only < 0) {
                fprintf(stderr, "sphear-gen scene export: --only %lld: expected a sample index >= 0\n", only);
                goto usage_fail;
            }
        } else if (!strcmp(name, "--seed")) {
            if (parse_int("--seed", v, &seed)) goto usage_fail;
            if (rcp_check_int("dataset.seed", seed, &err)) {
                fprintf(stderr, "sphear-gen scene export: --seed: %s\n", err.msg);
                goto usage_fail;
            }
            have_seed = 1;
        } else if (!strcmp(name, "--threads")) {
            if (parse_int("--threads", v, &x)) goto usage_fail;
            if (x < 1 || x > RT_MAX_THREADS) {
                fprintf(stderr, "sphear-gen scene export: --threads %lld: expected 1..%d\n", x, RT_MAX_THREADS);
                goto usage_fail;
            }
            threads = (int)x;
        } else if (!strcmp(name, "-o") || !strcmp(name, "--model")) {
            if (!v || !*v) {
                fprintf(stderr, "sphear-gen scene export: %s expects a path\n", name);
                goto usage_fail;
            }
            if (name[1] == 'o') out = v;
            else model = v;
        } else { /* --set */
            if (!v || !strchr(v, '=')) {
                fprintf(stderr, "sphear-gen scene export: --set expects key.path=value, got '%s'\n", v ? v : "");
                goto usage_fail;
            }
            sets[nsets++] = v;
        }
    }
    if (!recipe || !out || only < 0) {
        fprintf(stderr, "sphear-gen scene export: RECIPE.toml, --only and -o are required\n\n%s", scene_usage);
        goto usage_fail;
    }

    sp_err err;
    rcp_recipe *r = NULL;
    hm_model *m = NULL;
    pl_pipeline *pl = NULL;
    smp_sample s;
    int have_s = 0;
    char model_path[4096];
    if (rcp_load(recipe, sets, nsets, &r, &err)) {
        fprintf(stderr, "sphear-gen scene export: %s\n", err.msg);
        free(sets);
        return CMD_EXIT_INPUT;
    }
    free(sets);
    sets = NULL;
    long long n = (long long)rcp_int(r, "dataset.count");
    if (only >= n) {
        fprintf(stderr, "sphear-gen scene export: --only %lld: outside the samples 0..%lld of this recipe "
                        "(dataset.count %lld)\n", only, n - 1, n);
        rcp_free(r);
        return CMD_EXIT_USAGE;
    }
    rc = CMD_EXIT_FAIL;
    uint64_t sd = (uint64_t)(have_seed ? seed : rcp_int(r, "dataset.seed"));
    if (pl_check_inputs(r, &err) || ds_find_model(model, model_path, sizeof model_path, &err) ||
        hm_model_load(model_path, &m, &err) || !(pl = pl_new(r, m, threads, &err)) || smp_init(&s, r, &err))
        goto done;
    have_s = 1;
    if (smp_draw(&s, sd, (uint64_t)only, &err) || pl_export_scene(pl, &s, out, &err)) {
        sp_err_prefix(&err, "sample %lld", only);
        goto done;
    }
    fprintf(stderr, "scene export: wrote %s/scene.json (sample %lld)\n", out, only);
    rc = CMD_EXIT_OK;
done:
    if (rc) {
        fprintf(stderr, "sphear-gen scene export: %s\n", err.msg);
        rc = cmd_exit_code(&err);
    }
    if (have_s) smp_free(&s);
    pl_free(pl);
    hm_model_free(m);
    rcp_free(r);
    return rc;
usage_fail:
    free(sets);
    return rc;
}

int cmd_scene(int argc, char **argv)
{
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        fputs(scene_usage, stdout);
        return CMD_EXIT_OK;
    }
    if (argc >= 2 && !strcmp(argv[1], "export")) return scene_export(argc - 1, argv + 1);
    fprintf(stderr, "sphear-gen scene: expected 'export' (see sphear-gen scene --help)\n\n%s", scene_usage);
    return CMD_EXIT_USAGE;
}
