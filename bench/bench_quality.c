/* bench_quality: image error per CPU-second of the render settings (spp, denoise, adaptive).
 *
 *   bench_quality [N] [CONFIGS] [THREADS]
 *   (N samples, default 4, or 2 with BENCH_QUALITY_QUICK=1; CONFIGS a comma list of the
 *   configuration names below, default all; BENCH_QUALITY_REF_SPP the reference spp, 1024)
 *
 * The samples are the first N of recipes/landmarks.toml (its seed) whose hair style is neither
 * bald nor buzz, the first of them lit by the dark "night" HDRI and the others by HDRIs not yet
 * used, so the list is fixed for a recipe. Each is rendered once as a converged reference
 * (plain path tracing at the reference spp, no denoise, no adaptive sampling), cached in
 * BENCH_CACHE_DIR keyed by the sources that make the plain image (BENCH_CODE_HASH, from CMake),
 * the recipe text, the index and the spp; then under each configuration. Per configuration it
 * prints the CPU and wall seconds per sample (the whole pl_run: model, hair, scene, render,
 * denoise), and the RMSE and relative MSE of the display-referred 8-bit image against the
 * reference over the whole frame and over the head + hair pixels (reference label != 0), and
 * the ratios of time and RMSE to plain 32 and plain 64 spp. The reference shares its first
 * samples with the configurations (same seed), which lowers every error slightly (~spp/1024 of
 * the variance). Figures only; nothing is asserted. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "dataset.h"
#include "hm.h"
#include "hr_gen.h"
#include "pipeline.h"
#include "progress.h"
#include "recipe.h"
#include "rt_denoise.h"
#include "sample.h"
#include "sp_paths.h"

#ifndef BENCH_CODE_HASH
#define BENCH_CODE_HASH "unknown"
#endif
#ifndef BENCH_CACHE_DIR
#define BENCH_CACHE_DIR "bench-cache"
#endif

typedef struct config {
    const char *name;
    int spp, denoise;
    double threshold;
} config;

static const config configs[] = {
    {"plain16", 16, 0, 0},       {"plain32", 32, 0, 0},       {"plain64", 64, 0, 0},
    {"dn8", 8, 1, 0},            {"dn16", 16, 1, 0},          {"dn32", 32, 1, 0},
    {"ad64_t01", 64, 0, 0.01},   {"ad64_t02", 64, 0, 0.02},   {"ad128_t02", 128, 0, 0.02},
    {"ad32_t02_dn", 32, 1, 0.02}, {"ad32_t04_dn", 32, 1, 0.04}, {"ad64_t04_dn", 64, 1, 0.04},
};
#define NCONF ((int)(sizeof configs / sizeof configs[0]))

/* Denoiser variants tried on the plain renders with BENCH_QUALITY_TUNE=1 (0: the default). */
#define NVAR 8
static rt_dn_params variant(int v)
{
    rt_dn_params p = rt_dn_params_default();
    switch (v) {
    case 1: p.sigma_color = 2; p.sigma_albedo = 0.1f; break;
    case 2: p.sigma_color = 2; p.sigma_albedo = 0.1f; p.normal_power = 32; break;
    case 3: p.sigma_color = 2; p.sigma_albedo = 0.1f; p.iterations = 3; break;
    case 4: p.sigma_color = 2; p.sigma_albedo = 0.05f; p.normal_power = 32; p.iterations = 3; break;
    case 5: p.sigma_color = 1; p.sigma_albedo = 0.1f; p.normal_power = 32; break;
    case 6: p.sigma_color = 3; p.sigma_albedo = 0.1f; p.normal_power = 16; p.iterations = 4; break;
    case 7: p.sigma_color = 2; p.sigma_albedo = 0.1f; p.normal_power = 16; p.iterations = 2; break;
    default: break;
    }
    return p;
}

static rt_frame *copy_frame(const rt_frame *f)
{
    sp_err err;
    rt_frame *c = rt_frame_new(f->width, f->height, &err);
    if (!c) abort();
    size_t n = (size_t)f->width * (size_t)f->height;
    memcpy(c->rgb, f->rgb, 12 * n);
    memcpy(c->alpha, f->alpha, 4 * n);
    memcpy(c->depth, f->depth, 4 * n);
    memcpy(c->normal, f->normal, 12 * n);
    memcpy(c->tmpl, f->tmpl, 12 * n);
    memcpy(c->albedo, f->albedo, 12 * n);
    memcpy(c->label, f->label, 2 * n);
    memcpy(c->variance, f->variance, 4 * n);
    memcpy(c->samples, f->samples, 4 * n);
    return c;
}

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static uint64_t fnv(const void *data, size_t n, uint64_t h)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

typedef struct ref_img {
    uint64_t index;
    uint8_t *rgb;    /* 3n display-referred */
    uint16_t *label; /* n */
} ref_img;

static int load_ref(const char *path, ref_img *r, size_t n)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    int ok = fread(r->rgb, 1, 3 * n, f) == 3 * n && fread(r->label, sizeof(uint16_t), n, f) == n;
    fclose(f);
    return ok ? 0 : -1;
}

static void save_ref(const char *path, const ref_img *r, size_t n)
{
    mkdir(BENCH_CACHE_DIR, 0777);
    FILE *f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "bench_quality: cannot write %s (no cache)\n", path);
        return;
    }
    fwrite(r->rgb, 1, 3 * n, f);
    fwrite(r->label, sizeof(uint16_t), n, f);
    fclose(f);
}

typedef struct stats {
    double cpu, wall, se_all, se_head, rel_all, rel_head;
    double n_all, n_head, samples_taken;
} stats;

static void accumulate(stats *st, const uint8_t *img, const ref_img *r, size_t n)
{
    const double eps = (0.01 * 255) * (0.01 * 255);
    for (size_t i = 0; i < n; i++) {
        int head = r->label[i] != 0;
        for (size_t k = 0; k < 3; k++) {
            double d = (double)img[3 * i + k] - (double)r->rgb[3 * i + k];
            double ref = (double)r->rgb[3 * i + k];
            double rel = d * d / (ref * ref + eps);
            st->se_all += d * d;
            st->rel_all += rel;
            if (head) {
                st->se_head += d * d;
                st->rel_head += rel;
            }
        }
        st->n_all += 3;
        if (head) st->n_head += 3;
    }
}

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    const char *quick = getenv("BENCH_QUALITY_QUICK");
    int nsamp = argc > 1 ? atoi(argv[1]) : (quick && *quick && *quick != '0' ? 2 : 4);
    const char *only = argc > 2 ? argv[2] : NULL;
    int threads = argc > 3 ? atoi(argv[3]) : 0;
    const char *rs = getenv("BENCH_QUALITY_REF_SPP");
    int ref_spp = rs && atoi(rs) > 0 ? atoi(rs) : 1024;
    char recipe[4096];
    sp_err err;
    if (sp_root_path("recipes/landmarks.toml", recipe, sizeof recipe, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    uint64_t rhash = 0xcbf29ce484222325ull;
    FILE *rf = fopen(recipe, "rb");
    if (!rf) {
        fprintf(stderr, "bench_quality: cannot read %s\n", recipe);
        return 1;
    }
    char chunk[4096];
    size_t got_bytes;
    while ((got_bytes = fread(chunk, 1, sizeof chunk, rf)) > 0) rhash = fnv(chunk, got_bytes, rhash);
    fclose(rf);
    rcp_recipe *r;
    char mp[4096];
    hm_model *m;
    if (rcp_load(recipe, NULL, 0, &r, &err) || ds_find_model(NULL, mp, sizeof mp, &err) ||
        hm_model_load(mp, &m, &err)) {
        fprintf(stderr, "bench_quality: %s\n", err.msg);
        return 1;
    }
    pl_pipeline *pl = pl_new(r, m, threads, &err);
    smp_sample s;
    if (!pl || smp_init(&s, r, &err)) {
        fprintf(stderr, "bench_quality: %s\n", err.msg);
        return 1;
    }
    uint64_t seed = (uint64_t)rcp_int(r, "dataset.seed");
    int w = (int)rcp_int(r, "image.width"), h = (int)rcp_int(r, "image.height");
    size_t n = (size_t)w * (size_t)h;

    /* the fixed list of samples */
    ref_img *refs = calloc((size_t)nsamp, sizeof *refs);
    char used[16][256];
    int nused = 0, got = 0;
    for (uint64_t i = 0; got < nsamp && i < 2000; i++) {
        if (smp_draw(&s, seed, i, &err)) {
            fprintf(stderr, "bench_quality: %s\n", err.msg);
            return 1;
        }
        if (s.hair.p.style == HR_STYLE_BALD || s.hair.p.style == HR_STYLE_BUZZ) continue;
        int dup = 0;
        for (int k = 0; k < nused; k++) dup |= !strcmp(used[k], s.lighting.hdri);
        if (dup || (got == 0 && strcmp(s.lighting.hdri, "night"))) continue;
        if (nused < 16) snprintf(used[nused++], sizeof used[0], "%s", s.lighting.hdri);
        refs[got].index = i;
        refs[got].rgb = malloc(3 * n);
        refs[got].label = malloc(n * sizeof(uint16_t));
        printf("sample %llu: hdri %s, hair style %d\n", (unsigned long long)i, s.lighting.hdri, s.hair.p.style);
        got++;
    }
    nsamp = got;
    uint8_t *img = malloc(3 * n);

    /* references */
    for (int k = 0; k < nsamp; k++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/quality-%s-%016llx-%llu-%d.bin", BENCH_CACHE_DIR, BENCH_CODE_HASH,
                 (unsigned long long)rhash, (unsigned long long)refs[k].index, ref_spp);
        if (!load_ref(path, &refs[k], n)) continue;
        const pl_result *res;
        if (smp_draw(&s, seed, refs[k].index, &err)) return 1;
        s.image.spp = ref_spp;
        s.image.denoise = 0;
        s.image.noise_threshold = 0;
        double t0 = progress_now();
        if (pl_run(pl, &s, &res, &err)) {
            fprintf(stderr, "bench_quality: reference %llu: %s\n", (unsigned long long)refs[k].index, err.msg);
            return 1;
        }
        pl_display(pl, res->frame, 0, refs[k].rgb);
        memcpy(refs[k].label, res->frame->label, n * sizeof(uint16_t));
        save_ref(path, &refs[k], n);
        fprintf(stderr, "reference %llu: %d spp, %.1f s wall\n", (unsigned long long)refs[k].index, ref_spp,
                progress_now() - t0);
    }

    stats st[NCONF], vst[NCONF][NVAR];
    memset(st, 0, sizeof st);
    memset(vst, 0, sizeof vst);
    const char *tv = getenv("BENCH_QUALITY_TUNE");
    int tune = tv && *tv && *tv != '0';
    for (int c = 0; c < NCONF; c++) {
        if (only && !strstr(only, configs[c].name)) continue;
        for (int k = 0; k < nsamp; k++) {
            const pl_result *res;
            if (smp_draw(&s, seed, refs[k].index, &err)) return 1;
            s.image.spp = configs[c].spp;
            s.image.denoise = configs[c].denoise;
            s.image.noise_threshold = configs[c].threshold;
            double c0 = cpu_now(), t0 = progress_now();
            if (pl_run(pl, &s, &res, &err)) {
                fprintf(stderr, "bench_quality: %s\n", err.msg);
                return 1;
            }
            st[c].cpu += cpu_now() - c0;
            st[c].wall += progress_now() - t0;
            double taken = 0;
            for (size_t i = 0; i < n; i++) taken += res->frame->samples[i];
            st[c].samples_taken += taken / (double)n;
            pl_display(pl, res->frame, 0, img);
            accumulate(&st[c], img, &refs[k], n);
            if (tune && !configs[c].denoise && configs[c].threshold == 0) {
                /* denoiser variants on this very render (BENCH_QUALITY_TUNE=1) */
                rt_frame *fc = copy_frame(res->frame);
                for (int v = 0; v < NVAR; v++) {
                    memcpy(fc->rgb, res->frame->rgb, 3 * n * sizeof(float));
                    rt_dn_params dp = variant(v);
                    double c1 = cpu_now();
                    if (rt_denoise(fc, &dp, NULL, &err)) return 1;
                    vst[c][v].cpu += cpu_now() - c1;
                    pl_display(pl, fc, 0, img);
                    accumulate(&vst[c][v], img, &refs[k], n);
                }
                rt_frame_free(fc);
            }
        }
        fprintf(stderr, "%s done\n", configs[c].name);
    }

    printf("recipe %s, %d samples, reference %d spp, code %s\n", recipe, nsamp, ref_spp, BENCH_CODE_HASH);
    printf("%-13s %6s %7s %7s %9s %9s %9s %9s %8s %8s %8s %8s\n", "config", "spp", "cpu_s", "wall_s",
           "rmse_all", "rmse_head", "relmse_a", "relmse_h", "cpu/p32", "rmse/p32", "cpu/p64", "rmse/p64");
    int i32 = 1, i64 = 2;
    for (int c = 0; c < NCONF; c++) {
        if (st[c].n_all == 0) continue;
        double cpu = st[c].cpu / nsamp, wall = st[c].wall / nsamp;
        double ra = sqrt(st[c].se_all / st[c].n_all), rh = st[c].n_head > 0 ? sqrt(st[c].se_head / st[c].n_head) : 0;
        char r32c[16] = "-", r32e[16] = "-", r64c[16] = "-", r64e[16] = "-";
        if (st[i32].n_all > 0) {
            snprintf(r32c, sizeof r32c, "%.2f", cpu / (st[i32].cpu / nsamp));
            snprintf(r32e, sizeof r32e, "%.2f", ra / sqrt(st[i32].se_all / st[i32].n_all));
        }
        if (st[i64].n_all > 0) {
            snprintf(r64c, sizeof r64c, "%.2f", cpu / (st[i64].cpu / nsamp));
            snprintf(r64e, sizeof r64e, "%.2f", ra / sqrt(st[i64].se_all / st[i64].n_all));
        }
        printf("%-13s %6.1f %7.2f %7.2f %9.3f %9.3f %9.5f %9.5f %8s %8s %8s %8s\n", configs[c].name,
               st[c].samples_taken / nsamp, cpu, wall, ra, rh, st[c].rel_all / st[c].n_all,
               st[c].n_head > 0 ? st[c].rel_head / st[c].n_head : 0, r32c, r32e, r64c, r64e);
    }
    for (int c = 0; c < NCONF && tune; c++)
        for (int v = 0; v < NVAR; v++) {
            if (vst[c][v].n_all == 0) continue;
            rt_dn_params dp = variant(v);
            printf("tune %-8s it %d sc %4.1f np %4.0f sz %.3f sa %.2f: denoise %.3f cpu s, rmse_all %.3f rmse_head %.3f relmse_a %.5f\n",
                   configs[c].name, dp.iterations, (double)dp.sigma_color, (double)dp.normal_power,
                   (double)dp.sigma_depth, (double)dp.sigma_albedo, vst[c][v].cpu / nsamp,
                   sqrt(vst[c][v].se_all / vst[c][v].n_all), sqrt(vst[c][v].se_head / vst[c][v].n_head),
                   vst[c][v].rel_all / vst[c][v].n_all);
        }
    for (int k = 0; k < nsamp; k++) {
        free(refs[k].rgb);
        free(refs[k].label);
    }
    free(refs);
    free(img);
    smp_free(&s);
    pl_free(pl);
    hm_model_free(m);
    rcp_free(r);
    return 0;
}
