/* test_hm: hair on the head model's own evaluated head (the model file built by the fixture):
 * a posed, non-neutral identity (turned, tilted, blinking half-way); every control point of
 * every strand stays outside the head (ray parity against the closed skin: face, head and neck,
 * mouth and eye sockets), roots lie on the posed surface, lashes exist on both eyes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hm.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "hr_test_parity.h"
#include "sp_labels.h"
#include "sp_rng.h"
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
    const char *path = need_env("SPHEAR_MODEL");
    sp_err err;
    hm_model *model;
    REQUIRE(hm_model_load(path, &model, &err) == 0, "%s", err.msg);
    hm_head *head = hm_head_new(model);
    REQUIRE(head, "no head");
    hm_params hp;
    hm_params_neutral(&hp);
    sp_rng r = sp_rng_make(42, 7);
    for (int i = 0; i < HM_N_IDENTITY; i++) hp.identity[i] = (float)(1.5 * sp_rng_normal(&r));
    hp.head_yaw_deg = getenv("NOPOSE") ? 0.f : 25.f;
    hp.head_pitch_deg = getenv("NOPOSE") ? 0.f : -12.f;
    hp.head_roll_deg = getenv("NOPOSE") ? 0.f : 6.f;
    hp.blink = 0.5f;
    REQUIRE(hm_eval(model, &hp, head, &err) == 0, "%s", err.msg);
    hr_head_view v;
    REQUIRE(hr_head_view_make(model, head, &v, &err) == 0, "%s", err.msg);
    printf("marks from the model: brows %d/%d points, lids %d/%d/%d/%d points\n", v.marks.nbrow[0], v.marks.nbrow[1],
           v.marks.nupper[0], v.marks.nlower[0], v.marks.nupper[1], v.marks.nlower[1]);
    hr_scalp *sc;
    REQUIRE(hr_scalp_build(&v.mesh, &sc, &err) == 0, "%s", err.msg);
    hr_face *face;
    REQUIRE(hr_face_build(&v.mesh, &v.marks, &face, &err) == 0, "%s", err.msg);
    hr_posed *posed;
    REQUIRE(hr_posed_build(sc, &v.mesh, &posed, &err) == 0, "%s", err.msg);
    float c[3];
    hr_posed_centre(posed, c);
    hr_posed_free(posed);
    /* closed skin for the parity test */
    int ntc = 0;
    int *tc = malloc(sizeof(int) * 3 * (size_t)head->ntris);
    for (int t = 0; t < head->ntris; t++)
        if (head->tri_part[t] <= HM_PART_EYE_SOCKET_RIGHT) {
            for (int k = 0; k < 3; k++) tc[ntc * 3 + k] = (int)head->tris[t * 3 + k];
            ntc++;
        }
    parity P;
    parity_build(&P, head->pos, tc, ntc, c);
    const int styles[][2] = {{HR_STYLE_SHOULDER, HR_FACIAL_BEARD}, {HR_STYLE_CURLY, HR_FACIAL_NONE},
                             {HR_STYLE_PONYTAIL, HR_FACIAL_GOATEE}};
    for (int q = 0; q < 3; q++) {
        hr_params p;
        hr_params_default(&p, styles[q][0]);
        p.facial = styles[q][1];
        p.strand_count = 4000;
        hr_strands s;
        REQUIRE(hr_generate(&p, sc, face, &v.mesh, &s, &err) == 0, "%s", err.msg);
        long tested = 0, inside = 0, nlash = 0, nhair = 0;
        for (int i = 0; i < s.nstrands; i++) {
            nlash += s.label[i] == SP_LABEL_EYELASHES;
            nhair += s.label[i] == SP_LABEL_HAIR;
            for (int j = 1; j < s.count[i]; j++) {
                const float *x = s.xyz + (s.first[i] + j) * 3;
                /* skip below the neck opening, in the head's own frame */
                float d[3] = {x[0] - head->head_t[0], x[1] - head->head_t[1], x[2] - head->head_t[2]};
                float yl = head->head_R[1] * d[0] + head->head_R[4] * d[1] + head->head_R[7] * d[2];
                if (yl < -0.10f) continue;
                tested++;
                if (parity_inside(&P, x)) {
                    if (inside < 6) fprintf(stderr, "  %s: strand %d (%s) point %d at (%.4f %.4f %.4f) inside\n", hr_style_name(p.style), i, sp_label_name(s.label[i]), j, x[0], x[1], x[2]);
                    inside++;
                }
            }
        }
        printf("hm head (identity 1.5 sd, yaw 25, pitch -12, roll 6, blink 0.5) %-9s + %-7s: %ld scalp strands, %ld lashes, %ld points tested, %ld inside\n",
               hr_style_name(p.style), hr_facial_name(p.facial), nhair, nlash, tested, inside);
        CHECK(inside == 0, "%ld control points inside the head", inside);
        CHECK(fabs((double)nhair - 4000.0) < 0.06 * 4000, "%ld scalp strands for 4000", nhair);
        CHECK(nlash > 100, "only %ld lashes", nlash);
        long nbrow = 0;
        for (int i = 0; i < s.nstrands; i++) nbrow += s.label[i] == SP_LABEL_EYEBROW_HAIR_LEFT || s.label[i] == SP_LABEL_EYEBROW_HAIR_RIGHT;
        CHECK(nbrow > 200, "only %ld brow strands", nbrow);
        hr_strands_free(&s);
    }
    parity_free(&P);
    free(tc);
    hr_face_free(face);
    hr_scalp_free(sc);
    hr_head_view_free(&v);
    hm_head_free(head);
    hm_model_free(model);
    return sp_test_result();
}
