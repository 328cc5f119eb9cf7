/* bench_render: speed and noise of the path tracer on a head-like scene.
 *
 * The head is the dataset's: the model's neutral head (sp_model_path) with appearance maps and
 * the head material presets of gen/scene (textured skin, wet mouth, teeth, eyeball under a
 * refracting cornea, thin tear film), lit by Blender's studio HDRI (sc_env); it renders at
 * 256x256 and 512x512 with
 * 16 and 64 spp. Prints, per image: seconds (median of runs), Mrays/s, the ratio to Embree's
 * raw single-ray throughput on the same scene (camera rays only, rtcIntersect1 on the same
 * pool: the practical upper bound), and the RMSE against a high-spp reference of the same view.
 * Also the BVH build choices (build quality, compact flag, refit vs rebuild), the HDRI
 * table build, and the cost of 20k strands of a generated shoulder-length style as round or flat
 * curves of the dataset's basis.
 *
 *   bench_render [--threads N] [--quick] [--png DIR]
 * --quick: fewer runs and a cheaper reference (a smoke run); --png: write the renders there. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ap.h"
#include "hm.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "hr_scalp.h"
#include "img.h"
#include "rt.h"
#include "rt_internal.h"
#include "sc_camera.h"
#include "sc_env.h"
#include "sc_hair.h"
#include "sc_head.h"
#include "sc_surface.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_paths.h"
#include "sp_rng.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the head: model, maps and hair, through gen/scene ---- */
typedef struct bench_head {
    hm_model *model;
    hm_head *head;
    ap_raster *raster;
    ap_maps maps;
    hr_head_view view;
    hr_scalp *scalp;
    hr_face *face;
    hr_strands hair; /* 20k scalp strands of the shoulder-length style, widened */
} bench_head;

static int head_load(bench_head *b, sp_err *err)
{
    char mp[4096];
    memset(b, 0, sizeof *b);
    if (sp_model_path(NULL, mp, sizeof mp, NULL, err) || hm_model_load(mp, &b->model, err)) return -1;
    if (!(b->head = hm_head_new(b->model))) return sp_err_set(err, "out of memory");
    hm_params hp;
    hm_params_neutral(&hp);
    if (hm_eval(b->model, &hp, b->head, err)) return -1;
    ap_surface surf;
    sc_ap_surface(b->head, &surf);
    ap_params ap;
    ap_params_default(&ap);
    ap.resolution = 512;
    if (ap_surface_raster(&surf, ap.resolution, &b->raster, err) || ap_generate(&ap, 1, b->raster, 2, &b->maps, err))
        return -1;
    if (hr_head_view_make(b->model, b->head, &b->view, err) || hr_scalp_build(&b->view.mesh, &b->scalp, err) ||
        hr_face_build(&b->view.mesh, &b->view.marks, &b->face, err))
        return -1;
    hr_params p;
    hr_params_default(&p, HR_STYLE_SHOULDER);
    p.strand_count = 20000;
    if (hr_generate(&p, b->scalp, b->face, &b->view.mesh, &b->hair, err)) return -1;
    sc_hair_widen(&b->hair);
    return 0;
}

static void head_free(bench_head *b)
{
    hr_strands_free(&b->hair);
    hr_face_free(b->face);
    hr_scalp_free(b->scalp);
    hr_head_view_free(&b->view);
    ap_maps_free(&b->maps);
    ap_raster_free(b->raster);
    if (b->head) hm_head_free(b->head);
    if (b->model) hm_model_free(b->model);
}

/* The dataset's head (maps, all parts, no teeth dropped) and optionally its hair; the mesh id. */
static int add_head(rt_scene *s, const bench_head *b, int hair, int flat, sp_err *err)
{
    sc_builder *bl = sc_builder_new();
    if (!bl) return sp_err_set(err, "out of memory");
    sc_head_desc d = {b->head, &b->maps, NULL, hair ? &b->hair : NULL, flat, SC_HAIR_BASIS};
    int id = sc_builder_add(bl, s, &d, err) ? -1 : sc_builder_mesh_id(bl);
    sc_builder_free(bl);
    return id;
}

/* 20 degrees to the subject's left, a little from above, 75 cm from the face centre, a ~30
 * degree field of view */
static rt_camera head_camera(const hm_head *h, int w)
{
    float c[3], fh;
    sc_face_frame(h, c, &fh);
    sc_orbit o = {{c[0], c[1], c[2]}, 20.f, 5.7f, 0.f, 0.75f, 29.5f, {0.f, 0.f}};
    rt_camera cam;
    sc_camera_orbit(&cam, w, w, &o, NULL);
    return cam;
}

/* ---- Embree raw single-ray throughput (camera rays, same scene, same pool) ---- */
typedef struct raw_ctx {
    const rt_scene *s;
    const rt_camera *cam;
    int spp;
    sp_v3 o;
} raw_ctx;

static void raw_job(void *vctx, int item, int thread)
{
    (void)thread;
    const raw_ctx *c = vctx;
    int w = c->cam->width;
    int y = item;
    for (int x = 0; x < w; x++)
        for (int k = 0; k < c->spp; k++) {
            sp_rng r = sp_rng_make(sp_hash3(1, (uint64_t)y * (uint64_t)w + (uint64_t)x, (uint64_t)k), 7);
            float u = (float)x + sp_rng_f01(&r), v = (float)y + sp_rng_f01(&r);
            float xc = (u - c->cam->cx) / c->cam->fx, yc = (v - c->cam->cy) / c->cam->fy;
            const float(*R)[3] = c->cam->R;
            sp_v3 d = sp_v3_norm(sp_v3_make(R[0][0] * xc + R[1][0] * yc + R[2][0], R[0][1] * xc + R[1][1] * yc + R[2][1],
                                            R[0][2] * xc + R[1][2] * yc + R[2][2]));
            struct RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            struct RTCRayHit rh;
            memset(&rh, 0, sizeof rh);
            rh.ray.org_x = c->o.x; rh.ray.org_y = c->o.y; rh.ray.org_z = c->o.z;
            rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
            rh.ray.tfar = INFINITY;
            rh.ray.mask = 0xffffffffu;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(c->s->es, &ctx, &rh);
        }
}

static double raw_mrays(rt_scene *s, const rt_camera *cam, int spp)
{
    raw_ctx c = {s, cam, spp, sp_v3_make(0, 0, 0)};
    const float(*R)[3] = cam->R;
    c.o = sp_v3_make(-(R[0][0] * cam->t[0] + R[1][0] * cam->t[1] + R[2][0] * cam->t[2]),
                     -(R[0][1] * cam->t[0] + R[1][1] * cam->t[1] + R[2][1] * cam->t[2]),
                     -(R[0][2] * cam->t[0] + R[1][2] * cam->t[1] + R[2][2] * cam->t[2]));
    double t0 = now();
    rt_pool_run(&s->dev->pool, cam->height, raw_job, &c);
    double dt = now() - t0;
    return (double)cam->width * cam->height * spp / dt * 1e-6;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* RMSE over the pixels fully covered by the head in the reference (the background is the
 * environment itself: its only noise is anti-aliasing), and the head's mean, for scale. */
static double rmse(const rt_frame *a, const rt_frame *ref, double *mean)
{
    size_t n = (size_t)a->width * (size_t)a->height;
    double e = 0, m = 0;
    size_t cnt = 0;
    for (size_t i = 0; i < n; i++) {
        if (ref->alpha[i] < 1.0f) continue;
        for (int c = 0; c < 3; c++) {
            double d = a->rgb[3 * i + (size_t)c] - ref->rgb[3 * i + (size_t)c];
            e += d * d;
            m += ref->rgb[3 * i + (size_t)c];
        }
        cnt += 3;
    }
    *mean = cnt ? m / (double)cnt : 0;
    return cnt ? sqrt(e / (double)cnt) : 0;
}

static void write_png(const char *dir, const char *name, const rt_frame *f, const col_display *disp)
{
    if (!dir || !disp) return;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    size_t n = (size_t)f->width * (size_t)f->height;
    uint8_t *px = malloc(n * 3);
    col_display_apply(disp, f->rgb, NULL, (int)n, px);
    sp_err err;
    if (img_write_u8(path, f->width, f->height, 3, px, 0, &err) != 0) fprintf(stderr, "%s\n", err.msg);
    free(px);
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Median wall-clock seconds and Mrays/s; *cpu: median CPU seconds of the process (all threads),
 * which is what the render costs when the machine is shared and wall-clock is noisy. */
static double g_cpu;
static void render_timed(rt_scene *s, const rt_camera *cam, const rt_env *env, rt_settings st, int runs,
                         rt_frame *f, double *sec, double *mrays)
{
    sp_err err;
    double t[16], c[16];
    for (int r = 0; r < runs; r++) {
        double t0 = now(), c0 = cpu_now();
        if (rt_render(s, cam, env, &st, f, &err) != 0) { fprintf(stderr, "%s\n", err.msg); exit(1); }
        t[r] = now() - t0;
        c[r] = cpu_now() - c0;
    }
    qsort(t, (size_t)runs, sizeof t[0], cmp_d);
    qsort(c, (size_t)runs, sizeof c[0], cmp_d);
    *sec = t[runs / 2];
    g_cpu = c[runs / 2];
    *mrays = (double)f->rays / *sec * 1e-6;
}

int main(int argc, char **argv)
{
    int threads = 2, quick = 0, profile = 0;
    const char *pngdir = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--threads") && i + 1 < argc) threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (!strcmp(argv[i], "--png") && i + 1 < argc) pngdir = argv[++i];
        else if (!strcmp(argv[i], "--profile")) profile = 1;
    }
    sp_err err;
    bench_head m;
    double t0 = now();
    if (head_load(&m, &err) != 0) { fprintf(stderr, "%s\n", err.msg); return 1; }
    printf("head: %d vertices, %d triangles, %d hair strands (model, maps and hair %.3f s)\n", m.head->nverts,
           m.head->ntris, m.hair.nstrands, now() - t0);
    char hdri[4096];
    if (sc_hdri_path("studio", NULL, 0, hdri, sizeof hdri, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    t0 = now();
    sc_env *hdr = sc_env_load(hdri, 0, &err);
    if (!hdr) { fprintf(stderr, "%s\n", err.msg); return 1; }
    const rt_env *env = sc_env_rt(hdr);
    printf("hdri: %s, read + importance tables %.3f s\n", hdri, now() - t0);
    t0 = now();
    rt_device *dev = rt_device_new(threads, &err);
    if (!dev) { fprintf(stderr, "%s\n", err.msg); return 1; }
    printf("device: %d threads, start %.3f s\n", rt_device_threads(dev), now() - t0);

    col_display *disp = pngdir ? col_display_new("aces", &err) : NULL;
    if (pngdir) sp_mkdirs(pngdir, &err);
    if (profile) { /* just the 256x256 16 spp render, for perf */
        rt_scene *s = rt_scene_new(dev, NULL, &err);
        add_head(s, &m, 0, 0, &err);
        rt_scene_commit(s, &err);
        rt_settings st = rt_settings_default();
        st.max_depth = 4;
        st.env_rotation_deg = 200.0f;
        st.spp = 16;
        if (getenv("BENCH_DEPTH")) st.max_depth = atoi(getenv("BENCH_DEPTH"));
        if (getenv("BENCH_STRATEGY")) st.strategy = (enum rt_strategy)atoi(getenv("BENCH_STRATEGY"));
        rt_camera cam = head_camera(m.head, 256);
        rt_frame *f = rt_frame_new(256, 256, &err);
        double sec, mr;
        render_timed(s, &cam, env, st, 5, f, &sec, &mr);
        printf("256x256 16 spp: %.3f s (cpu %.3f s), %.2f Mrays/s, %llu rays\n", sec, g_cpu, mr, (unsigned long long)f->rays);
        if (getenv("BENCH_NOISE")) {
            rt_frame *ref = rt_frame_new(256, 256, &err);
            rt_settings rs = st;
            rs.spp = 512;
            rs.seed = 77;
            rt_render(s, &cam, env, &rs, ref, &err);
            double hm, e = rmse(f, ref, &hm);
            printf("head RMSE 16 spp vs 512 spp: %.4f (head mean %.4f, relative %.3f)\n", e, hm, e / hm);
            write_png(pngdir, "profile_16", f, disp);
            write_png(pngdir, "profile_ref", ref, disp);
            rt_frame_free(ref);
        }
        rt_frame_free(f);
        rt_scene_free(s);
        rt_device_free(dev);
        sc_env_free(hdr);
        col_display_free(disp);
        head_free(&m);
        return 0;
    }
    /* BVH build choices */
    const char *qn[4] = {"low", "medium", "high", "dynamic"};
    for (int q = 0; q < 4; q++)
        for (int compact = 0; compact < 2; compact++) {
            rt_scene_opts o = {(enum rt_build)(q == 3 ? RT_BUILD_MEDIUM : q), compact, q == 3};
            rt_scene *s = rt_scene_new(dev, &o, &err);
            double ta = now();
            add_head(s, &m, 0, 0, &err);
            double tb = now();
            rt_scene_commit(s, &err);
            double tc = now();
            rt_camera cam = head_camera(m.head, 256);
            double raw = raw_mrays(s, &cam, quick ? 4 : 16);
            printf("build %-6s compact %d: add %.4f s, commit %.4f s, raw camera rays %.2f Mrays/s\n", qn[q], compact,
                   tb - ta, tc - tb, raw);
            rt_scene_free(s);
        }
    /* refit vs rebuild for the next sample of the same topology */
    {
        rt_scene_opts o = {RT_BUILD_MEDIUM, 0, 1};
        rt_scene *s = rt_scene_new(dev, &o, &err);
        int id = add_head(s, &m, 0, 0, &err);
        rt_scene_commit(s, &err);
        float *p2 = malloc(sizeof(float) * 3 * (size_t)m.head->nverts);
        for (int i = 0; i < 3 * m.head->nverts; i++) p2[i] = m.head->pos[i] * 1.01f;
        double ta = now();
        int reps = 10;
        for (int r = 0; r < reps; r++) {
            rt_scene_update_mesh(s, id, r % 2 ? m.head->pos : p2, NULL, &err);
            rt_scene_commit(s, &err);
        }
        double trefit = (now() - ta) / reps;
        rt_scene_free(s);
        o.dynamic = 0;
        ta = now();
        for (int r = 0; r < reps; r++) {
            rt_scene *s2 = rt_scene_new(dev, &o, &err);
            add_head(s2, &m, 0, 0, &err);
            rt_scene_commit(s2, &err);
            rt_scene_free(s2);
        }
        double trebuild = (now() - ta) / reps;
        printf("next sample: update+refit (dynamic scene) %.4f s, new scene+add+build %.4f s\n", trefit, trebuild);
        free(p2);
    }

    /* the renders */
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    add_head(s, &m, 0, 0, &err);
    rt_scene_commit(s, &err);
    rt_settings st = rt_settings_default();
    st.max_depth = 4;
    st.rr_depth = 3;
    st.env_rotation_deg = 200.0f;
    st.seed = 1;
    int sizes[2] = {256, 512}, spps[2] = {16, 64};
    int runs = quick ? 1 : 3;
    printf("\nrenders (max_depth %d, median of %d runs, %d threads):\n", st.max_depth, runs, rt_device_threads(dev));
    for (int si = 0; si < 2; si++) {
        int W = sizes[si];
        rt_camera cam = head_camera(m.head, W);
        rt_frame *ref = rt_frame_new(W, W, &err), *f = rt_frame_new(W, W, &err);
        rt_settings rs = st;
        rs.spp = quick ? 128 : (W == 256 ? 1024 : 256);
        rs.seed = 999;
        double tr0 = now();
        rt_render(s, &cam, env, &rs, ref, &err);
        double tref = now() - tr0;
        double raw = raw_mrays(s, &cam, quick ? 4 : 16);
        char name[64];
        snprintf(name, sizeof name, "head_%d_ref", W);
        write_png(pngdir, name, ref, disp);
        for (int pi = 0; pi < 2; pi++) {
            rt_settings ss = st;
            ss.spp = spps[pi];
            double sec, mr, hm;
            render_timed(s, &cam, env, ss, runs, f, &sec, &mr);
            double e = rmse(f, ref, &hm);
            printf("  %dx%d %3d spp: %.3f s (cpu %.3f s), %.2f Mrays/s (%.0f%% shadow), raw camera rays %.2f Mrays/s, "
                   "ratio %.2f, head RMSE %.4f (head mean %.3f) vs %d spp ref (%.1f s)\n",
                   W, W, ss.spp, sec, g_cpu, mr, 100.0 * (double)f->shadow_rays / (double)f->rays, raw, mr / raw, e, hm,
                   rs.spp, tref);
            snprintf(name, sizeof name, "head_%d_%dspp", W, ss.spp);
            write_png(pngdir, name, f, disp);
        }
        rt_frame_free(ref);
        rt_frame_free(f);
    }
    rt_scene_free(s);

    /* hair cost */
    for (int shape = 0; shape < 2; shape++) {
        rt_scene_opts o = {RT_BUILD_MEDIUM, 1, 0};
        rt_scene *sh = rt_scene_new(dev, &o, &err);
        double ta = now();
        if (add_head(sh, &m, 1, shape, &err) < 0) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        double tb = now();
        rt_scene_commit(sh, &err);
        double tc = now();
        rt_camera cam = head_camera(m.head, 256);
        rt_frame *f = rt_frame_new(256, 256, &err);
        double raw = raw_mrays(sh, &cam, quick ? 4 : 16);
        rt_settings ss = st;
        ss.spp = 64;
        double sec, mr;
        render_timed(sh, &cam, env, ss, quick ? 1 : 3, f, &sec, &mr);
        printf("hair 20k %s strands (compact): add %.3f s, build %.3f s; 256x256 64 spp %.3f s (cpu %.3f s), %.2f "
               "Mrays/s, raw %.2f Mrays/s\n", shape ? "flat" : "round", tb - ta, tc - tb, sec, g_cpu, mr, raw);
        write_png(pngdir, shape ? "head_hair_flat" : "head_hair_round", f, disp);
        rt_frame_free(f);
        rt_scene_free(sh);
    }
    col_display_free(disp);
    rt_device_free(dev);
    sc_env_free(hdr);
    head_free(&m);
    return 0;
}
