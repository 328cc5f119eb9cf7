/* Landmark correctness end to end, on rendered samples: every visible FaceMesh point is
 * projected onto a pixel whose template coordinate (dense mask) is close to the landmark's
 * own template position, and whose segmentation label matches the landmark's anatomy:
 * nose tip on the nose, lip contour on lips, eye contours on the eye of the correct side,
 * iris centres on iris/pupil of the correct side. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hm.h"
#include "lmk.h"
#include "pipeline.h"
#include "recipe.h"
#include "sample.h"
#include "sp_labels.h"
#include "sp_test.h"

static const char text[] =
    "[image]\nwidth = 192\nheight = 192\nspp = 2\nmax_depth = 2\n"
    "[camera]\nyaw_deg = { uniform = [-15, 15] }\nface_fill = 0.6\n"
    "[head]\nexpression = { choice = [\"neutral\", \"smile\", \"surprise\"] }\n"
    "yaw_deg = { uniform = [-10, 10] }\ngaze_yaw_deg = { uniform = [-10, 10] }\n"
    "[hair]\nstyle = \"bald\"\n";

static int near_label(const rt_frame *f, float u, float v, const int *want, int nwant)
{
    int x0 = (int)floorf(u), y0 = (int)floorf(v);
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            int x = x0 + dx, y = y0 + dy;
            if (x < 0 || y < 0 || x >= f->width || y >= f->height) continue;
            int l = f->label[y * f->width + x];
            for (int k = 0; k < nwant; k++)
                if (l == want[k]) return 1;
        }
    return 0;
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

int main(void)
{
    sp_err err;
    const char *mp = sp_test_env("SPHEAR_MODEL", "assets/sphear-head.safetensors");
    hm_model *m;
    REQUIRE(hm_model_load(mp, &m, &err) == 0, "%s", err.msg);
    rcp_recipe *r;
    REQUIRE(rcp_load_string(text, sizeof text - 1, "landmarks-test.toml", NULL, NULL, 0, &r, &err) == 0,
            "%s", err.msg);

    /* template positions of the landmarks: the neutral mean head, unposed */
    hm_head *h0 = hm_head_new(m);
    hm_params p0;
    hm_params_neutral(&p0);
    REQUIRE(h0 && hm_eval(m, &p0, h0, &err) == 0, "%s", err.msg);
    float lm_tmpl[3 * HM_N_LANDMARKS];
    memcpy(lm_tmpl, h0->lm3d, sizeof lm_tmpl);
    hm_head_free(h0);

    pl_pipeline *pl = pl_new(r, m, 0, &err);
    REQUIRE(pl, "%s", err.msg);
    smp_sample s;
    REQUIRE(smp_init(&s, r, &err) == 0, "%s", err.msg);

    const lmk_group *groups = lmk_groups();
    int fails_region = 0, checks_region = 0;
    for (uint64_t idx = 0; idx < 4; idx++) {
        const pl_result *res;
        REQUIRE(smp_draw(&s, 11, idx, &err) == 0 && pl_run(pl, &s, &res, &err) == 0, "%s", err.msg);
        const rt_frame *f = res->frame;
        float dist[HM_N_LANDMARKS];
        int nd = 0;
        for (int i = 0; i < 468; i++) {
            if (res->vis[i] != PL_VIS_VISIBLE) continue;
            int x = (int)res->lm2d[2 * i], y = (int)res->lm2d[2 * i + 1];
            const float *t = f->tmpl + 3 * ((size_t)y * (size_t)f->width + (size_t)x);
            float d = sqrtf((t[0] - lm_tmpl[3 * i]) * (t[0] - lm_tmpl[3 * i]) +
                            (t[1] - lm_tmpl[3 * i + 1]) * (t[1] - lm_tmpl[3 * i + 1]) +
                            (t[2] - lm_tmpl[3 * i + 2]) * (t[2] - lm_tmpl[3 * i + 2]));
            dist[nd++] = d * 1000.0f; /* mm */
        }
        qsort(dist, (size_t)nd, sizeof dist[0], cmp_float);
        float med = nd ? dist[nd / 2] : 1e9f, p90 = nd ? dist[nd * 9 / 10] : 1e9f;
        printf("sample %llu (%s): %d visible face points; template distance at their pixels: "
               "median %.2f mm, 90%% %.2f mm\n", (unsigned long long)idx, s.expression, nd, med, p90);
        CHECK(nd > 300, "most face points visible on a near-frontal view (%d)", nd);
        CHECK(med < 3.0f, "median template distance %.2f mm", med);
        CHECK(p90 < 10.0f, "90th percentile template distance %.2f mm", p90);

        /* anatomy by segmentation label, correct side */
        static const int nose[] = {SP_LABEL_NOSE};
        static const int lips[] = {SP_LABEL_LIP_UPPER, SP_LABEL_LIP_LOWER};
        static const int eye_r[] = {SP_LABEL_EYELID_RIGHT, SP_LABEL_SCLERA_RIGHT, SP_LABEL_IRIS_RIGHT,
                                    SP_LABEL_PUPIL_RIGHT, SP_LABEL_TEAR_LINE};
        static const int eye_l[] = {SP_LABEL_EYELID_LEFT, SP_LABEL_SCLERA_LEFT, SP_LABEL_IRIS_LEFT,
                                    SP_LABEL_PUPIL_LEFT, SP_LABEL_TEAR_LINE};
        static const int iris_r[] = {SP_LABEL_IRIS_RIGHT, SP_LABEL_PUPIL_RIGHT};
        static const int iris_l[] = {SP_LABEL_IRIS_LEFT, SP_LABEL_PUPIL_LEFT};
        for (const lmk_group *g = groups; g->name; g++) {
            const int *want = NULL;
            int nwant = 0;
            if (!strcmp(g->name, "lips_outer") || !strcmp(g->name, "lips_inner")) { want = lips; nwant = 2; }
            else if (!strcmp(g->name, "eye_right")) { want = eye_r; nwant = 5; }
            else if (!strcmp(g->name, "eye_left")) { want = eye_l; nwant = 5; }
            else if (!strcmp(g->name, "nose_tip")) { want = nose; nwant = 1; }
            if (!want) continue;
            for (int k = 0; k < g->count; k++) {
                int i = g->index[k];
                if (res->vis[i] != PL_VIS_VISIBLE) continue;
                checks_region++;
                if (!near_label(f, res->lm2d[2 * i], res->lm2d[2 * i + 1], want, nwant)) {
                    fails_region++;
                    fprintf(stderr, "sample %llu: landmark %d (%s) at (%.1f, %.1f) not on its region\n",
                            (unsigned long long)idx, i, g->name, res->lm2d[2 * i], res->lm2d[2 * i + 1]);
                }
            }
        }
        for (int e = 0; e < 2; e++) {
            int c = e == 0 ? 468 : 473;
            if (res->vis[c] != PL_VIS_VISIBLE) continue;
            checks_region++;
            if (!near_label(f, res->lm2d[2 * c], res->lm2d[2 * c + 1], e == 0 ? iris_r : iris_l, 2)) {
                fails_region++;
                int px = (int)res->lm2d[2 * c], py = (int)res->lm2d[2 * c + 1];
                fprintf(stderr, "sample %llu: iris centre %d at (%.1f, %.1f) not on its iris: label %s\n",
                        (unsigned long long)idx, c, res->lm2d[2 * c], res->lm2d[2 * c + 1],
                        sp_label_name(f->label[py * f->width + px]));
            }
        }
    }
    printf("region checks: %d of %d landmarks on their anatomy\n", checks_region - fails_region, checks_region);
    CHECK(checks_region > 100, "enough region checks (%d)", checks_region);
    CHECK(fails_region * 20 <= checks_region, "at most 5%% off their region (%d of %d)", fails_region, checks_region);
    smp_free(&s);
    pl_free(pl);
    rcp_free(r);
    hm_model_free(m);
    return sp_test_result();
}
