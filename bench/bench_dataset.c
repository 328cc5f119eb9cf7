/* bench_dataset: seconds per sample and memory over a long run, in process.
 *
 *   bench_dataset [RECIPE] [N] [THREADS] [key=value]...
 *   (default recipes/landmarks.toml, 200 samples, all cores; key=value as --set)
 *
 * Runs the whole pipeline (sampling, model evaluation, scene, render, landmarks, display
 * transform, PNG/EXR/JSON encoding into a scratch directory) for N samples and prints the
 * seconds per sample split by stage, images per hour, and the resident memory after 10 samples
 * and at the end, so growth per sample is visible. Figures only; nothing is asserted. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dataset.h"
#include "hm.h"
#include "pipeline.h"
#include "progress.h"
#include "recipe.h"
#include "sample.h"
#include "sp_paths.h"

/* A "VmRSS:" / "VmHWM:" figure of /proc/self/status in kB, or -1. */
static long status_kb(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    if (!f) return -1;
    char line[256];
    long kb = -1;
    size_t n = strlen(key);
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, key, n)) kb = strtol(line + n, NULL, 10);
    fclose(f);
    return kb;
}

static long rss_kb(void) { return status_kb("VmRSS:"); }
static long peak_kb(void) { return status_kb("VmHWM:"); }

int main(int argc, char **argv)
{
    char def[4096];
    sp_err rerr;
    if (argc < 2 && sp_root_path("recipes/landmarks.toml", def, sizeof def, &rerr)) {
        fprintf(stderr, "%s\n", rerr.msg);
        return 1;
    }
    const char *recipe = argc > 1 ? argv[1] : def;
    int n = argc > 2 ? atoi(argv[2]) : 200;
    int threads = argc > 3 ? atoi(argv[3]) : 0;
    sp_err err;
    rcp_recipe *r;
    char mp[4096];
    hm_model *m;
    const char *const *sets = argc > 4 ? (const char *const *)argv + 4 : NULL;
    if (rcp_load(recipe, sets, argc > 4 ? argc - 4 : 0, &r, &err) || ds_find_model(NULL, mp, sizeof mp, &err) ||
        hm_model_load(mp, &m, &err)) {
        fprintf(stderr, "bench_dataset: %s\n", err.msg);
        return 1;
    }
    pl_pipeline *pl = pl_new(r, m, threads, &err);
    smp_sample s;
    if (!pl || smp_init(&s, r, &err)) {
        fprintf(stderr, "bench_dataset: %s\n", err.msg);
        return 1;
    }
    int w = (int)rcp_int(r, "image.width"), h = (int)rcp_int(r, "image.height");
    uint8_t *rgb8 = malloc((size_t)w * (size_t)h * 3);
    double t_eval = 0, t_render = 0, t_ap = 0, t0 = progress_now(), t_after10 = 0;
    long rss10 = 0;
    for (int i = 0; i < n; i++) {
        const pl_result *res;
        if (smp_draw(&s, 1, (uint64_t)i, &err) || pl_run(pl, &s, &res, &err)) {
            fprintf(stderr, "bench_dataset: sample %d: %s\n", i, err.msg);
            return 1;
        }
        pl_display(pl, res->frame, 0, rgb8);
        t_eval += res->seconds_eval;
        t_render += res->seconds_render;
        t_ap += res->seconds_appearance;
        if (i == 9) {
            rss10 = rss_kb();
            t_after10 = progress_now();
        }
        if (n >= 100 && (i + 1) % (n / 10) == 0)
            fprintf(stderr, "after %d samples: RSS %ld kB\n", i + 1, rss_kb());
    }
    double total = progress_now() - t0;
    printf("recipe %s: %dx%d, %lld spp, %d samples, %d threads\n", recipe, w, h,
           (long long)rcp_int(r, "image.spp"), n, threads);
    printf("seconds per sample: %.3f total (model eval %.4f, appearance maps %.3f, render %.3f, "
           "rest (hair, scene build, landmarks, display) %.3f)\n", total / n, t_eval / n, t_ap / n,
           t_render / n, (total - t_eval - t_render - t_ap) / n);
    printf("images per hour: %.0f\n", 3600.0 * n / total);
    if (n > 10)
        printf("memory: RSS after 10 samples %ld kB, after %d samples %ld kB (growth %.1f kB/sample "
               "over the last %d), peak %ld kB; steady-state %.3f s/sample\n",
               rss10, n, rss_kb(), (double)(rss_kb() - rss10) / (n - 10), n - 10, peak_kb(),
               (progress_now() - t_after10) / (n - 10));
    free(rgb8);
    smp_free(&s);
    pl_free(pl);
    hm_model_free(m);
    rcp_free(r);
    return 0;
}
