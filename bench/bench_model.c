/* bench_model: model file load time (float32 vs float16 deltas) and evaluation time per stage
 * (stage split in wall time; totals also in process CPU time, which a busy shared machine
 * disturbs less). Run from the build directory: ./bench/bench_model [MODEL]. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hm.h"
#include "hm_internal.h"
#include "sp_file.h"
#include "sp_paths.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU time of this process: less disturbed than wall time on a shared machine */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double load_time(const char *path, int reps)
{
    double best = 1e9;
    for (int r = 0; r < reps; r++) {
        hm_model *m;
        sp_err err;
        double t0 = now_s();
        if (hm_model_load(path, &m, &err)) { fprintf(stderr, "%s\n", err.msg); exit(1); }
        double t = now_s() - t0;
        if (t < best) best = t;
        hm_model_free(m);
    }
    return best;
}

int main(int argc, char **argv)
{
    char path[4096];
    hm_model *m;
    sp_err err;
    if (sp_model_path(argc > 1 ? argv[1] : NULL, path, sizeof path, NULL, &err) || hm_model_load(path, &m, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }

    /* float16 copy of the same model, to compare load times */
    const char *p16 = "bench-model-f16.safetensors";
    const char *meta[] = {"expression_names", NULL, NULL, NULL};
    {
        char names[2048] = "[";
        for (int i = 0; i < HM_N_EXPRESSION; i++) {
            strcat(names, "\"");
            strcat(names, hm_expression_name(i));
            strcat(names, i + 1 < HM_N_EXPRESSION ? "\"," : "\"]");
        }
        meta[1] = names;
        if (hm_model_write(m, p16, 1, meta, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    }
    double l32 = load_time(path, 3), l16 = load_time(p16, 3);
    printf("load: float32 deltas %.1f ms, float16 deltas %.1f ms (best of 3, warm page cache)\n", 1e3 * l32, 1e3 * l16);
    remove(p16);

    hm_head *h = hm_head_new(m);
    hm_params p;
    const int N = 40;
    const double *t = hm_head_timings(h);
    /* full evaluation: a new identity every time, all 53 expressions non-zero, pose and gaze */
    double base[5];
    memcpy(base, t, sizeof base);
    double t0 = now_s(), c0 = cpu_s();
    for (int i = 0; i < N; i++) {
        sp_rng r = sp_rng_make((uint64_t)i, 1);
        hm_params_neutral(&p);
        for (int k = 0; k < HM_N_IDENTITY; k++) p.identity[k] = (float)sp_rng_normal(&r);
        for (int k = 0; k < HM_N_EXPRESSION; k++) p.expression[k] = 0.02f + 0.3f * sp_rng_f01(&r);
        p.head_yaw_deg = 20; p.head_pitch_deg = -10; p.gaze_yaw_deg = 10; p.gaze_pitch_deg = 5; p.pupil = 0.3f;
        if (hm_eval(m, &p, h, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    }
    double full = (now_s() - t0) / N, full_cpu = (cpu_s() - c0) / N;
    printf("full eval (100 identity + 53 expression + 2 pupil shapes, gaze, pose, normals): %.2f ms wall, %.2f ms CPU\n",
           1e3 * full, 1e3 * full_cpu);
    printf("  identity %.2f ms, expression %.2f ms, gaze %.3f ms, pose %.2f ms, normals+gather+landmarks %.2f ms\n",
           1e3 * (t[0] - base[0]) / N, 1e3 * (t[1] - base[1]) / N, 1e3 * (t[2] - base[2]) / N,
           1e3 * (t[3] - base[3]) / N, 1e3 * (t[4] - base[4]) / N);
    /* cached identity: only expressions, gaze and pose change */
    memcpy(base, t, sizeof base);
    t0 = now_s();
    c0 = cpu_s();
    for (int i = 0; i < N; i++) {
        sp_rng r = sp_rng_make((uint64_t)i, 2);
        for (int k = 0; k < HM_N_EXPRESSION; k++) p.expression[k] = 0.02f + 0.3f * sp_rng_f01(&r);
        p.head_yaw_deg = (float)i;
        if (hm_eval(m, &p, h, &err)) { fprintf(stderr, "%s\n", err.msg); return 1; }
    }
    double cached = (now_s() - t0) / N, cached_cpu = (cpu_s() - c0) / N;
    printf("eval with cached identity (all 53 expressions): %.2f ms wall, %.2f ms CPU\n", 1e3 * cached, 1e3 * cached_cpu);
    printf("  identity %.3f ms, expression %.2f ms, gaze %.3f ms, pose %.2f ms, normals+gather+landmarks %.2f ms\n",
           1e3 * (t[0] - base[0]) / N, 1e3 * (t[1] - base[1]) / N, 1e3 * (t[2] - base[2]) / N,
           1e3 * (t[3] - base[3]) / N, 1e3 * (t[4] - base[4]) / N);
    hm_head_free(h);
    hm_model_free(m);
    return 0;
}
