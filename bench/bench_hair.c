/* bench_hair: how fast hair is made and what it costs to render.
 *
 * Prints: style generation (64^2 guides grown and fitted, resampled to 256^2), the pure
 * Legendre decode of 20k strands at 12 points, full scalp evaluation of 20k strands at 12
 * points (locate, decode, clumping, obstacle push-out), the posed-head obstacle build, face
 * hair; then render time of the head alone vs. with hair at 256^2 and 512^2 (round and flat
 * curves, and with LOD to a strand budget), one thread, as CPU seconds of the process. The
 * scenes are gen/scene's (the plain head preset, one HAIR material per melanin bin, the
 * dataset's curve basis SC_HAIR_BASIS), so the figures are what the dataset pays.
 * Run from the build directory: ./bench/bench_hair [model.safetensors] (default: sp_model_path) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hm.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "rt.h"
#include "sc_camera.h"
#include "sc_hair.h"
#include "sc_head.h"
#include "sp_labels.h"
#include "sp_paths.h"

/* CPU time of the process (all its threads): the machine this runs on is shared, and wall
 * time there measures the neighbours; every figure below uses one thread. */
static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Build + render seconds for the head with (optionally) strands s. */
static int render_cost(rt_device *dev, const hm_head *h, const hr_strands *s, int flat, int size, int spp,
                       double *build_s, double *render_s, double *coverage)
{
    sp_err err;
    rt_scene_opts so = {RT_BUILD_MEDIUM, 1, 0};
    rt_scene *sc = rt_scene_new(dev, &so, &err);
    if (!sc) { fprintf(stderr, "%s\n", err.msg); return -1; }
    double t0 = now();
    sc_head_desc hd = {h, NULL, NULL, s, flat, SC_HAIR_BASIS};
    if (sc_add_head(sc, &hd, &err) || rt_scene_commit(sc, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        rt_scene_free(sc);
        return -1;
    }
    *build_s = now() - t0;
    rt_env *env = rt_env_new_constant(0.8f, 0.8f, 0.8f, &err);
    rt_camera cam;
    /* 35 degrees to the subject's left, 0.95 m away, 30 degree field of view */
    sc_orbit view = {{0.f, 0.005f, 0.01f}, 35.f, 0.f, 0.f, 0.95f, 30.f, {0.f, 0.f}};
    sc_camera_orbit(&cam, size, size, &view, NULL);
    rt_settings st = rt_settings_default();
    st.spp = spp;
    st.max_depth = 6;
    rt_frame *fr = rt_frame_new(size, size, &err);
    t0 = now();
    int rc = rt_render(sc, &cam, env, &st, fr, &err);
    *render_s = now() - t0;
    if (rc) fprintf(stderr, "%s\n", err.msg);
    /* hair coverage: fraction of pixels whose centre sees a hair strand */
    long nh = 0;
    for (int i = 0; i < size * size; i++) nh += fr->label[i] == SP_LABEL_HAIR;
    *coverage = (double)nh / (size * size);
    rt_frame_free(fr);
    rt_env_free(env);
    rt_scene_free(sc);
    return rc;
}

int main(int argc, char **argv)
{
    char mp[4096];
    sp_err err;
    hm_model *model;
    if (sp_model_path(argc > 1 ? argv[1] : NULL, mp, sizeof mp, NULL, &err) || hm_model_load(mp, &model, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    hm_head *head = hm_head_new(model);
    hm_params hp;
    hm_params_neutral(&hp);
    for (int i = 0; i < 10; i++) hp.identity[i] = (i % 2 ? -0.8f : 0.8f);
    hp.head_yaw_deg = 10.f;
    if (hm_eval(model, &hp, head, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    hr_head_view v;
    hr_scalp *scalp;
    hr_face *face;
    double t0 = now();
    if (hr_head_view_make(model, head, &v, &err) || hr_scalp_build(&v.mesh, &scalp, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    double t_scalp = now() - t0;
    t0 = now();
    if (hr_face_build(&v.mesh, &v.marks, &face, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    double t_face = now() - t0;
    printf("per model (once): scalp lookup %.1f ms, face-hair regions %.1f ms\n", t_scalp * 1e3, t_face * 1e3);

    hr_posed *posed;
    t0 = now();
    const int reps = 5;
    for (int r = 0; r < reps; r++) {
        if (hr_posed_build(scalp, &v.mesh, &posed, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
        if (r + 1 < reps) hr_posed_free(posed);
    }
    printf("per head: posed frames + obstacle maps %.1f ms\n", (now() - t0) / reps * 1e3);

    const int styles[] = {HR_STYLE_SHORT, HR_STYLE_SHOULDER, HR_STYLE_LONG_STRAIGHT, HR_STYLE_CURLY, HR_STYLE_PONYTAIL};
    hr_style keep = {0};
    for (unsigned q = 0; q < sizeof styles / sizeof *styles; q++) {
        hr_params p;
        hr_params_default(&p, styles[q]);
        hr_style st;
        t0 = now();
        if (hr_style_generate(&p, scalp, &v.mesh, 256, &st, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
        double tg = now() - t0;
        p.strand_count = 20000;
        p.points = 12;
        hr_strands s = {0};
        t0 = now();
        if (hr_style_evaluate(&st, &p, scalp, posed, &s, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
        double te = now() - t0;
        printf("style %-14s: generate (64^2 guides -> 256^2) %6.1f ms; evaluate %d strands x %d points %6.1f ms "
               "(%.2f us/strand)\n",
               hr_style_name(styles[q]), tg * 1e3, s.nstrands, s.count[0], te * 1e3, te / s.nstrands * 1e6);
        hr_strands_free(&s);
        if (q == 1) keep = st;
        else hr_style_free(&st);
    }
    /* the pure decode: 20k coefficient vectors to 12 TBN points */
    {
        float w[12 * HR_NB], out[36], coef[HR_NCOEF];
        hr_eval_matrix(12, w);
        double acc = 0;
        t0 = now();
        for (int i = 0; i < 20000; i++) {
            for (int k = 0; k < HR_NCOEF; k++) coef[k] = keep.coef[(size_t)(i % (keep.res * keep.res)) * HR_NCOEF + (size_t)k];
            hr_strand_eval_tbn(coef, 12, w, out);
            acc += out[35];
        }
        double td = now() - t0;
        printf("decode only: 20000 strands x 12 points %.2f ms (checksum %.3g)\n", td * 1e3, acc);
    }
    hr_params p;
    hr_params_default(&p, HR_STYLE_SHOULDER);
    p.facial = HR_FACIAL_BEARD;
    hr_strands fs = {0};
    t0 = now();
    if (hr_face_evaluate(face, &p, posed, &fs, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    printf("face hair (brows, lashes, full beard): %d strands in %.1f ms\n", fs.nstrands, (now() - t0) * 1e3);
    hr_strands_free(&fs);

    /* render cost */
    p.strand_count = 20000;
    p.facial = HR_FACIAL_NONE;
    hr_strands s = {0};
    if (hr_style_evaluate(&keep, &p, scalp, posed, &s, &err) || hr_face_evaluate(face, &p, posed, &s, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    hr_strands lod;
    if (hr_strands_lod(&s, 5000, 3, &lod, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    rt_device *dev = rt_device_new(1, &err);
    if (!dev) { fprintf(stderr, "%s\n", err.msg); return 1; }
    const int spp = 4;
    printf("render, 1 thread, %d spp, shoulder-length style %d strands x %d points (+ brows, lashes):\n", spp, s.nstrands,
           s.count[0]);
    for (int size = 256; size <= 512; size *= 2) {
        double b0, r0, c0, b1, r1, c1, b2, r2, c2, b3, r3, c3;
        if (render_cost(dev, head, NULL, 0, size, spp, &b0, &r0, &c0) ||
            render_cost(dev, head, &s, 0, size, spp, &b1, &r1, &c1) ||
            render_cost(dev, head, &s, 1, size, spp, &b2, &r2, &c2) ||
            render_cost(dev, head, &lod, 0, size, spp, &b3, &r3, &c3))
            return 1;
        printf("  %3d^2: head only   build %6.1f ms render %7.1f ms\n", size, b0 * 1e3, r0 * 1e3);
        printf("  %3d^2: + round     build %6.1f ms render %7.1f ms (x%.1f), hair covers %.1f %% of pixels\n", size,
               b1 * 1e3, r1 * 1e3, r1 / r0, 100 * c1);
        printf("  %3d^2: + flat      build %6.1f ms render %7.1f ms (x%.1f), hair covers %.1f %%\n", size, b2 * 1e3,
               r2 * 1e3, r2 / r0, 100 * c2);
        printf("  %3d^2: + LOD 5000  build %6.1f ms render %7.1f ms (x%.1f), hair covers %.1f %% (%d strands)\n", size,
               b3 * 1e3, r3 * 1e3, r3 / r0, 100 * c3, lod.nstrands);
    }
    rt_device_free(dev);
    hr_strands_free(&lod);
    hr_strands_free(&s);
    hr_style_free(&keep);
    hr_posed_free(posed);
    hr_face_free(face);
    hr_scalp_free(scalp);
    hr_head_view_free(&v);
    hm_head_free(head);
    hm_model_free(model);
    return 0;
}
