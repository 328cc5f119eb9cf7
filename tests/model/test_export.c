/* model.test_export: `sphear-gen model export` writes head.obj (parts as groups) and
 * landmarks.json; both read back and agree with an in-process evaluation. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hm.h"
#include "sp_file.h"
#include "sp_test.h"

/* An environment variable ctest sets; the test is skipped (exit 77) without it. */
static const char *need_env(const char *name)
{
    const char *v = getenv(name);
    if (!v || !*v) {
        printf("SKIP: $%s not set (ctest sets it; see tests/CMakeLists.txt)\n", name);
        exit(77);
    }
    return v;
}

int main(void)
{
    const char *bin = need_env("SPHEAR_BIN");
    const char *model = need_env("SPHEAR_MODEL");
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "'%s' model export -o test-out/model/export --model '%s' --identity-seed 5 "
             "--expression smile --gaze-yaw-deg 15 --gaze-pitch-deg -5", bin, model);
    REQUIRE(system(cmd) == 0, "%s failed", cmd);
    sp_err err;
    char *obj, *js;
    size_t ol, jl;
    REQUIRE(sp_file_read_all("test-out/model/export/head.obj", &obj, &ol, &err) == 0, "%s", err.msg);
    REQUIRE(sp_file_read_all("test-out/model/export/landmarks.json", &js, &jl, &err) == 0, "%s", err.msg);

    hm_model *m;
    REQUIRE(hm_model_load(model, &m, &err) == 0, "%s", err.msg);
    hm_head *h = hm_head_new(m);
    REQUIRE(h, "head");
    hm_params p;
    hm_params_neutral(&p);
    sp_rng r = sp_rng_make(5, sp_hash_str("identity"));
    for (int i = 0; i < HM_N_IDENTITY; i++) p.identity[i] = (float)sp_rng_normal(&r);
    REQUIRE(hm_expression_preset("smile", 1.0f, p.expression, &err) == 0, "%s", err.msg);
    p.gaze_yaw_deg = 15;
    p.gaze_pitch_deg = -5;
    REQUIRE(hm_eval(m, &p, h, &err) == 0, "%s", err.msg);

    /* OBJ: vertex count, faces, groups, and vertex positions equal to the evaluation */
    int nv = 0, nf = 0, ng = 0;
    double dmax = 0;
    for (char *line = strtok(obj, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == 'v' && line[1] == ' ') {
            float x, y, z;
            if (sscanf(line + 2, "%f %f %f", &x, &y, &z) == 3 && nv < h->nverts) {
                dmax = fmax(dmax, fabs(x - h->pos[3 * nv]) + fabs(y - h->pos[3 * nv + 1]) + fabs(z - h->pos[3 * nv + 2]));
            }
            nv++;
        } else if (line[0] == 'f') nf++;
        else if (line[0] == 'g') ng++;
    }
    CHECK(nv == h->nverts, "head.obj has %d vertices, expected %d", nv, h->nverts);
    CHECK(nf == h->ntris, "head.obj has %d faces, expected %d", nf, h->ntris);
    CHECK(ng == HM_PART_COUNT, "head.obj has %d groups, expected %d", ng, HM_PART_COUNT);
    CHECK(dmax < 1e-5, "head.obj positions differ from eval by %g", dmax);

    cJSON *j = cJSON_Parse(js);
    REQUIRE(j, "landmarks.json is not JSON");
    cJSON *lm = cJSON_GetObjectItem(j, "landmarks_3d");
    REQUIRE(cJSON_IsArray(lm) && cJSON_GetArraySize(lm) == HM_N_LANDMARKS, "landmarks_3d is not 478 points");
    double lmax = 0;
    for (int i = 0; i < HM_N_LANDMARKS; i++) {
        cJSON *pt = cJSON_GetArrayItem(lm, i);
        REQUIRE(cJSON_GetArraySize(pt) == 3, "landmark %d not [x,y,z]", i);
        for (int k = 0; k < 3; k++) lmax = fmax(lmax, fabs(cJSON_GetArrayItem(pt, k)->valuedouble - h->lm3d[3 * i + k]));
    }
    CHECK(lmax < 1e-5, "landmarks.json differs from eval by %g", lmax);
    printf("export: %d vertices, %d faces, %d groups; max position diff %g, landmark diff %g\n", nv, nf, ng, dmax, lmax);
    cJSON_Delete(j);
    free(obj);
    free(js);
    hm_head_free(h);
    hm_model_free(m);
    return sp_test_result();
}
