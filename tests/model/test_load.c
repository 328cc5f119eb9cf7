/* model.test_load: the built model file loads, has the expected parts and sizes, evaluation is
 * deterministic with unit normals, and broken model files give errors instead of crashes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hm.h"
#include "sp_file.h"
#include "sp_labels.h"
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

static void random_params(hm_params *p, uint64_t seed)
{
    hm_params_neutral(p);
    sp_rng r = sp_rng_make(seed, 7);
    for (int i = 0; i < HM_N_IDENTITY; i++) p->identity[i] = (float)sp_rng_normal(&r);
    hm_expression_random(&r, 5, 1.0f, p->expression);
    p->head_yaw_deg = 40 * (sp_rng_f01(&r) - 0.5f);
    p->head_pitch_deg = 30 * (sp_rng_f01(&r) - 0.5f);
    p->gaze_yaw_deg = 30 * (sp_rng_f01(&r) - 0.5f);
    p->blink = 0.3f;
}

int main(void)
{
    const char *path = need_env("SPHEAR_MODEL");
    hm_model *m;
    sp_err err;
    REQUIRE(hm_model_load(path, &m, &err) == 0, "%s", err.msg);
    hm_head *h = hm_head_new(m);
    REQUIRE(h, "hm_head_new");
    printf("%d vertices, %d triangles\n", h->nverts, h->ntris);
    CHECK(h->nverts >= 26367 && h->nverts < 40000, "nverts %d", h->nverts);
    CHECK(h->ntris > 50000, "ntris %d", h->ntris);

    /* parts: contiguous, covering, every kept part present, 32 teeth */
    int acc = 0;
    for (int p = 0; p < HM_PART_COUNT; p++) {
        CHECK(h->part_first[p] == acc, "part %s starts at %d, expected %d", hm_part_name(p), h->part_first[p], acc);
        CHECK(h->part_count[p] > 0, "part %s empty", hm_part_name(p));
        for (int t = h->part_first[p]; t < h->part_first[p] + h->part_count[p]; t++)
            if (h->tri_part[t] != p) { CHECK(0, "triangle %d in range of %s has part %d", t, hm_part_name(p), h->tri_part[t]); break; }
        acc += h->part_count[p];
    }
    CHECK(acc == h->ntris, "parts cover %d of %d triangles", acc, h->ntris);
    for (int k = 0; k < HM_N_TEETH; k++)
        CHECK(h->tooth_first[k] == h->part_first[HM_PART_TOOTH0 + k] && h->tooth_count[k] > 50, "tooth %d range", k);
    for (int t = 0; t < h->ntris; t++) {
        if (h->tri_label[t] >= SP_LABEL_COUNT || h->tri_label[t] == SP_LABEL_BACKGROUND) { CHECK(0, "triangle %d label %d", t, h->tri_label[t]); break; }
    }
    /* metres: the head is ~15-25 cm wide */
    float xmin = 1e9f, xmax = -1e9f;
    for (int i = 0; i < h->nverts; i++) { xmin = fminf(xmin, h->pos[3 * i]); xmax = fmaxf(xmax, h->pos[3 * i]); }
    CHECK(xmax - xmin > 0.15f && xmax - xmin < 0.30f, "head width %.3f m", xmax - xmin);
    /* neutral: pos == tmpl */
    double dmax = 0;
    for (int i = 0; i < 3 * h->nverts; i++) dmax = fmax(dmax, fabs(h->pos[i] - h->tmpl[i]));
    CHECK(dmax < 1e-6, "neutral head differs from the template by %g m", dmax);

    /* determinism + unit normals under random parameters; a second head gives the same bytes */
    hm_head *h2 = hm_head_new(m);
    REQUIRE(h2, "second head");
    for (int s = 0; s < 3; s++) {
        hm_params p;
        random_params(&p, 100 + (uint64_t)s);
        REQUIRE(hm_eval(m, &p, h, &err) == 0, "%s", err.msg);
        hm_params q;
        random_params(&q, 999);
        REQUIRE(hm_eval(m, &q, h2, &err) == 0, "%s", err.msg); /* different state first */
        REQUIRE(hm_eval(m, &p, h2, &err) == 0, "%s", err.msg);
        CHECK(memcmp(h->pos, h2->pos, sizeof(float) * 3 * (size_t)h->nverts) == 0, "eval not deterministic (seed %d)", s);
        CHECK(memcmp(h->lm3d, h2->lm3d, sizeof h->lm3d) == 0, "landmarks not deterministic");
        double worst = 0;
        for (int i = 0; i < h->nverts; i++) {
            const float *n = h->nrm + 3 * i;
            worst = fmax(worst, fabs(sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) - 1.0));
        }
        CHECK(worst < 1e-4, "normal length off by %g", worst);
        /* rotation matrix is orthonormal */
        const float *R = h->head_R;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double d = R[3 * a] * R[3 * b] + R[3 * a + 1] * R[3 * b + 1] + R[3 * a + 2] * R[3 * b + 2];
                CHECK(fabs(d - (a == b)) < 1e-5, "head_R not orthonormal");
            }
    }
    /* pose: the face turns rigidly about the neck pivot: lm' = R lm + t */
    {
        hm_params p;
        hm_params_neutral(&p);
        REQUIRE(hm_eval(m, &p, h, &err) == 0, "%s", err.msg);
        float lm0[3 * HM_N_LANDMARKS];
        memcpy(lm0, h->lm3d, sizeof lm0);
        p.head_yaw_deg = 30;
        p.head_pitch_deg = -15;
        p.head_roll_deg = 5;
        REQUIRE(hm_eval(m, &p, h, &err) == 0, "%s", err.msg);
        double worst = 0;
        for (int i = 0; i < HM_N_LANDMARKS; i++)
            for (int k = 0; k < 3; k++) {
                const float *R = h->head_R;
                double q = R[3 * k] * lm0[3 * i] + R[3 * k + 1] * lm0[3 * i + 1] + R[3 * k + 2] * lm0[3 * i + 2] + h->head_t[k];
                worst = fmax(worst, fabs(q - h->lm3d[3 * i + k]));
            }
        CHECK(worst < 1e-5, "posed landmarks differ from R lm + t by %g m", worst);
        /* yaw 30: the nose tip moves towards +x */
        CHECK(h->lm3d[3] > lm0[3] + 0.02f, "yaw did not turn the face towards +x");
        /* the bottom of the neck stays put */
        double ymin = 1e9, moved = 0;
        for (int i = 0; i < h->nverts; i++) ymin = fmin(ymin, h->tmpl[3 * i + 1]);
        for (int i = 0; i < h->nverts; i++)
            if (h->tmpl[3 * i + 1] < ymin + 0.01)
                for (int k = 0; k < 3; k++) moved = fmax(moved, fabs(h->pos[3 * i + k] - h->tmpl[3 * i + k]));
        CHECK(moved < 1e-5, "the bottom of the neck moved by %g m", moved);
        printf("pose: landmarks follow R, t to %.2g m; neck bottom still\n", worst);
    }
    hm_params bad;
    hm_params_neutral(&bad);
    bad.expression[3] = NAN;
    CHECK(hm_eval(m, &bad, h, &err) != 0, "NaN expression accepted");
    hm_head_free(h2);
    hm_head_free(h);
    hm_model_free(m);

    /* broken files: missing, truncated, garbage header, wrong tensor bytes */
    char *buf;
    size_t len;
    REQUIRE(sp_file_read_all(path, &buf, &len, &err) == 0, "%s", err.msg);
    sp_mkdirs("test-out/model", &err);
    const char *bp = "test-out/model/broken.safetensors";
    CHECK(hm_model_load("test-out/model/does-not-exist.safetensors", &m, &err) != 0 && strstr(err.msg, "not found"), "missing: %s", err.msg);
    printf("missing: %s\n", err.msg);
    REQUIRE(sp_file_write_atomic(bp, buf, len / 2, &err) == 0, "%s", err.msg);
    CHECK(hm_model_load(bp, &m, &err) != 0, "truncated file loaded");
    printf("truncated: %s\n", err.msg);
    REQUIRE(sp_file_write_atomic(bp, "\x10\0\0\0\0\0\0\0{\"a\": garbage!!}", 24, &err) == 0, "%s", err.msg);
    CHECK(hm_model_load(bp, &m, &err) != 0, "garbage header loaded");
    printf("garbage: %s\n", err.msg);
    buf[0] = (char)0xff; buf[5] = 0x7f;
    REQUIRE(sp_file_write_atomic(bp, buf, len, &err) == 0, "%s", err.msg);
    CHECK(hm_model_load(bp, &m, &err) != 0, "bad header length loaded");
    printf("bad length: %s\n", err.msg);
    free(buf);
    return sp_test_result();
}
