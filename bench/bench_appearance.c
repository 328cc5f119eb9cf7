/* bench_appearance: how long one sample's appearance maps take.
 * Prints the median of several runs of ap_generate at a few resolutions (the raster is built
 * once per model and timed separately), and the time of the chromophore albedo alone.
 * Uses the real model when one loads ($SPHEAR_MODEL or the data root's, sp_model_path), else the
 * synthetic surface (says which).
 * Run from the build directory: ./bench/bench_appearance */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ap.h"
#include "hm.h"
#include "sp_paths.h"
#include "sc_surface.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double cpu(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    ap_surface surf;
    void *synth = NULL;
    hm_model *model = NULL;
    hm_head *head = NULL;
    char mp[4096];
    if (sp_model_path(NULL, mp, sizeof mp, NULL, &err) == 0 && hm_model_load(mp, &model, &err) == 0 &&
        (head = hm_head_new(model))) {
        hm_params hp;
        hm_params_neutral(&hp);
        if (hm_eval(model, &hp, head, &err) == 0) sc_ap_surface(head, &surf);
        else { hm_head_free(head); head = NULL; }
    }
    if (!head) {
        if (ap_surface_synthetic(&surf, &synth, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
        printf("surface: synthetic (no usable model: %s)\n", err.msg);
    } else {
        printf("surface: model %s (%d triangles)\n", mp, surf.ntris);
    }
    double t0 = now();
    float rgb[3];
    for (int i = 0; i < 100; i++) ap_skin_albedo(0.01f + 0.004f * (float)i, 0.7f, 0.02f, 0.75f, rgb);
    printf("ap_skin_albedo (41 wavelengths): %.1f us per call\n", (now() - t0) / 100 * 1e6);
    static const int res[] = {256, 512, 1024};
    for (int ri = 0; ri < 3; ri++) {
        ap_raster *r = NULL;
        t0 = now();
        if (ap_surface_raster(&surf, res[ri], &r, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
        double tr = now() - t0;
        enum { N = 7 };
        double ts[N], tc[N], t2[N];
        for (int k = 0; k < N; k++) {
            ap_params p;
            p.resolution = res[ri];
            sp_rng rng = sp_rng_make(7, (uint64_t)k);
            ap_params_sample(1 + k % 6, &rng, &p, &err);
            p.freckles = 0.5f;
            p.stubble = 0.5f;
            p.age = 70.0f;
            ap_maps m;
            memset(&m, 0, sizeof m);
            t0 = now();
            double c0 = cpu();
            if (ap_generate(&p, (uint64_t)k, r, 1, &m, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
            ts[k] = now() - t0;
            tc[k] = cpu() - c0;
            /* the same sample again into the same buffers, on 2 threads */
            t0 = now();
            if (ap_generate(&p, (uint64_t)k, r, 2, &m, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
            t2[k] = now() - t0;
            ap_maps_free(&m);
        }
        qsort(ts, N, sizeof ts[0], cmp);
        qsort(tc, N, sizeof tc[0], cmp);
        qsort(t2, N, sizeof t2[0], cmp);
        printf("resolution %4d (face %dx%d + 4 tiles of %d): raster %.1f ms (once per model); ap_generate "
               "1 thread median %.1f ms wall, %.1f ms CPU; 2 threads reusing buffers median %.1f ms wall\n",
               res[ri], res[ri], res[ri], res[ri] / 2 < 512 ? res[ri] / 2 : 512, tr * 1e3, ts[N / 2] * 1e3,
               tc[N / 2] * 1e3, t2[N / 2] * 1e3);
        ap_raster_free(r);
    }
    if (head) hm_head_free(head);
    if (model) hm_model_free(model);
    ap_surface_synthetic_free(synth);
    return 0;
}
