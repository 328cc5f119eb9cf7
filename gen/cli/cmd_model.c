/* cmd_model: `sphear-gen model build` (ICT-FaceKit + FaceMesh -> model file) and
 * `sphear-gen model export` (one evaluated head as head.obj + landmarks.json, for people
 * to look at in a mesh viewer and for tests to read back). */
#include "cmd.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hm.h"
#include "sp_file.h"
#include "sp_paths.h"
#include "sp_rng.h"

/* The model file to write or read when none is given: $SPHEAR_MODEL, else the data root's
 * assets/sphear-head.safetensors (sp_model_path); NULL with a message on stderr. */
static const char *default_model_path(const char *who, char *buf, size_t n)
{
    sp_err err;
    if (sp_model_path(NULL, buf, n, NULL, &err)) {
        fprintf(stderr, "sphear-gen model %s: %s (or give the model file)\n", who, err.msg);
        return NULL;
    }
    return buf;
}

static int usage(void)
{
    fprintf(stderr,
            "usage: sphear-gen model build [--ict DIR] [--facemesh FILE] [-o MODEL]\n"
            "       sphear-gen model export -o DIR [--identity-seed S] [--expression NAME]\n"
            "                               [--gaze-yaw-deg Y] [--gaze-pitch-deg P] [--model FILE]\n");
    return CMD_EXIT_USAGE;
}

static int cmd_build(int argc, char **argv)
{
    const char *ict = NULL, *fm = NULL, *out = NULL;
    char defbuf[4096];
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--ict") && i + 1 < argc) ict = argv[++i];
        else if (!strcmp(argv[i], "--facemesh") && i + 1 < argc) fm = argv[++i];
        else if (!strcmp(argv[i], "-o") && i + 1 < argc) out = argv[++i];
        else { fprintf(stderr, "sphear-gen model build: unexpected argument \"%s\"\n", argv[i]); return usage(); }
    }
    if (!out && !(out = default_model_path("build", defbuf, sizeof defbuf))) return CMD_EXIT_INPUT;
    hm_build_report r;
    sp_err err;
    if (hm_model_build(ict, fm, out, &r, &err)) {
        fprintf(stderr, "sphear-gen model build: %s\n", err.msg);
        return CMD_EXIT_INPUT;
    }
    printf("wrote %s: %d vertices, %d triangles (import %.2f s, total %.2f s)\n", out, r.nverts, r.ntris,
           r.import_seconds, r.total_seconds);
    printf("landmark registration (468 FaceMesh points on the ICT neutral, mm):\n"
           "  similarity only: mean %.2f max %.2f (scale %.4f)\n"
           "  after non-rigid ICP: mean %.2f max %.2f\n"
           "  final snap/projection moved: mean %.2f max %.2f\n"
           "  eye corners 33/133/362/263 vs ICT 36/39/42/45: mean %.2f max %.2f\n",
           r.rigid_mean_mm, r.rigid_max_mm, r.similarity_scale, r.icp_mean_mm, r.icp_max_mm,
           r.snap_mean_mm, r.snap_max_mm, r.eye_corner_mean_mm, r.eye_corner_max_mm);
    return CMD_EXIT_OK;
}

static int write_export(const hm_head *h, const char *dir, sp_err *err)
{
    char path[4096];
    if (sp_mkdirs(dir, err)) return -1;
    size_t cap = (size_t)h->nverts * 160 + (size_t)h->ntris * 80 + HM_PART_COUNT * 32 + 4096, n = 0; /* bounds of the formats below */
    char *b = malloc(cap);
    if (!b) return sp_err_set(err, "out of memory");
    n += (size_t)snprintf(b + n, cap - n, "# sphear-gen head (metres; +y up, +z forward, +x subject's left)\n");
    for (int i = 0; i < h->nverts; i++)
        n += (size_t)snprintf(b + n, cap - n, "v %.6f %.6f %.6f\n", h->pos[3 * i], h->pos[3 * i + 1], h->pos[3 * i + 2]);
    for (int i = 0; i < h->nverts; i++)
        n += (size_t)snprintf(b + n, cap - n, "vt %.6f %.6f\n", h->uv[2 * i], h->uv[2 * i + 1]);
    for (int i = 0; i < h->nverts; i++)
        n += (size_t)snprintf(b + n, cap - n, "vn %.5f %.5f %.5f\n", h->nrm[3 * i], h->nrm[3 * i + 1], h->nrm[3 * i + 2]);
    for (int p = 0; p < HM_PART_COUNT; p++) {
        if (!h->part_count[p]) continue;
        n += (size_t)snprintf(b + n, cap - n, "g %s\n", hm_part_name(p));
        for (int t = h->part_first[p]; t < h->part_first[p] + h->part_count[p]; t++) {
            unsigned a = h->tris[3 * t] + 1, c = h->tris[3 * t + 1] + 1, d = h->tris[3 * t + 2] + 1;
            n += (size_t)snprintf(b + n, cap - n, "f %u/%u/%u %u/%u/%u %u/%u/%u\n", a, a, a, c, c, c, d, d, d);
        }
    }
    snprintf(path, sizeof path, "%s/head.obj", dir);
    int rc = sp_file_write_atomic(path, b, n, err);
    free(b);
    if (rc) return -1;
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "units", "m");
    cJSON_AddStringToObject(j, "frame", "+y up, +z forward out of the face, +x subject's left");
    cJSON *lm = cJSON_AddArrayToObject(j, "landmarks_3d");
    for (int i = 0; i < HM_N_LANDMARKS; i++) {
        cJSON *p = cJSON_CreateArray();
        for (int k = 0; k < 3; k++) cJSON_AddItemToArray(p, cJSON_CreateNumber((double)h->lm3d[3 * i + k]));
        cJSON_AddItemToArray(lm, p);
    }
    cJSON *eyes = cJSON_AddArrayToObject(j, "gaze");
    for (int e = 0; e < 2; e++) {
        cJSON *o = cJSON_CreateObject();
        cJSON_AddStringToObject(o, "eye", e == HM_EYE_RIGHT ? "right" : "left");
        cJSON *c = cJSON_AddArrayToObject(o, "origin"), *d = cJSON_AddArrayToObject(o, "direction");
        for (int k = 0; k < 3; k++) {
            cJSON_AddItemToArray(c, cJSON_CreateNumber(h->eye_centre[e][k]));
            cJSON_AddItemToArray(d, cJSON_CreateNumber(h->gaze_dir[e][k]));
        }
        cJSON_AddItemToArray(eyes, o);
    }
    char *s = cJSON_Print(j);
    cJSON_Delete(j);
    snprintf(path, sizeof path, "%s/landmarks.json", dir);
    rc = sp_file_write_atomic(path, s, strlen(s), err);
    free(s);
    return rc;
}

static int cmd_export(int argc, char **argv)
{
    const char *out = NULL, *expr = NULL, *model = NULL;
    char defbuf[4096];
    long long seed = -1;
    float gy = 0, gp = 0;
    for (int i = 1; i < argc; i++) {
        char *end = NULL;
        if (!strcmp(argv[i], "-o") && i + 1 < argc) out = argv[++i];
        else if (!strcmp(argv[i], "--model") && i + 1 < argc) model = argv[++i];
        else if (!strcmp(argv[i], "--expression") && i + 1 < argc) expr = argv[++i];
        else if (!strcmp(argv[i], "--identity-seed") && i + 1 < argc) {
            seed = strtoll(argv[++i], &end, 10);
            if (!*argv[i] || *end || seed < 0) { fprintf(stderr, "sphear-gen model export: --identity-seed expects a non-negative integer, got \"%s\"\n", argv[i]); return CMD_EXIT_USAGE; }
        } else if ((!strcmp(argv[i], "--gaze-yaw-deg") || !strcmp(argv[i], "--gaze-pitch-deg")) && i + 1 < argc) {
            float v = strtof(argv[i + 1], &end);
            if (!*argv[i + 1] || *end) { fprintf(stderr, "sphear-gen model export: %s expects a number, got \"%s\"\n", argv[i], argv[i + 1]); return CMD_EXIT_USAGE; }
            if (!strcmp(argv[i], "--gaze-yaw-deg")) gy = v; else gp = v;
            i++;
        } else { fprintf(stderr, "sphear-gen model export: unexpected argument \"%s\"\n", argv[i]); return usage(); }
    }
    if (!out) { fprintf(stderr, "sphear-gen model export: -o DIR is required\n"); return usage(); }
    if (!model && !(model = default_model_path("export", defbuf, sizeof defbuf))) return CMD_EXIT_INPUT;
    hm_params p;
    hm_params_neutral(&p);
    sp_err err;
    if (expr && hm_expression_preset(expr, 1.0f, p.expression, &err)) {
        fprintf(stderr, "sphear-gen model export: %s\n", err.msg);
        return CMD_EXIT_USAGE;
    }
    if (seed >= 0) {
        sp_rng r = sp_rng_make((uint64_t)seed, sp_hash_str("identity"));
        for (int i = 0; i < HM_N_IDENTITY; i++) p.identity[i] = (float)sp_rng_normal(&r);
    }
    p.gaze_yaw_deg = gy;
    p.gaze_pitch_deg = gp;
    hm_model *m;
    if (hm_model_load(model, &m, &err)) { fprintf(stderr, "sphear-gen model export: %s\n", err.msg); return CMD_EXIT_INPUT; }
    hm_head *h = hm_head_new(m);
    int rc = CMD_EXIT_OK;
    if (!h) { fprintf(stderr, "sphear-gen model export: out of memory\n"); rc = CMD_EXIT_FAIL; }
    else if (hm_eval(m, &p, h, &err) || write_export(h, out, &err)) {
        fprintf(stderr, "sphear-gen model export: %s\n", err.msg);
        rc = CMD_EXIT_FAIL;
    } else
        printf("wrote %s/head.obj and %s/landmarks.json\n", out, out);
    hm_head_free(h);
    hm_model_free(m);
    return rc;
}

int cmd_model(int argc, char **argv)
{
    if (argc < 2) return usage();
    if (!strcmp(argv[1], "build")) return cmd_build(argc - 1, argv + 1);
    if (!strcmp(argv[1], "export")) return cmd_export(argc - 1, argv + 1);
    fprintf(stderr, "sphear-gen model: unknown subcommand \"%s\"\n", argv[1]);
    return usage();
}
