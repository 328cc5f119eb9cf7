/* test_nonfinite: hair generation on a head mesh carrying a NaN (or an absurd value) at scalp
 * and brow vertices fails with a clear error instead of handing NaN to the renderer, and does
 * not hang or crash; the same head without the NaN generates normally. Skips (exit 77) if the
 * model file is missing. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "hm.h"
#include "hr_gen.h"
#include "hr_hm.h"
#include "sp_test.h"

int main(void)
{
    const char *path = getenv("SPHEAR_MODEL");
    struct stat st;
    if (!path || stat(path, &st) != 0) {
        printf("SKIP: model file %s not found (SPHEAR_MODEL; the model.build fixture makes it)\n", path ? path : "(unset)");
        return 77;
    }
    sp_err err;
    hm_model *model;
    REQUIRE(hm_model_load(path, &model, &err) == 0, "%s", err.msg);
    hm_head *head = hm_head_new(model);
    REQUIRE(head, "no head");
    hr_head_view v;
    REQUIRE(hr_head_view_make(model, head, &v, &err) == 0, "%s", err.msg);
    hr_scalp *sc;
    REQUIRE(hr_scalp_build(&v.mesh, &sc, &err) == 0, "%s", err.msg);
    hr_face *face;
    REQUIRE(hr_face_build(&v.mesh, &v.marks, &face, &err) == 0, "%s", err.msg);
    hr_params p;
    hr_params_default(&p, HR_STYLE_SHOULDER);
    p.facial = HR_FACIAL_BEARD;
    p.strand_count = 2000;
    hr_strands s;
    REQUIRE(hr_generate(&p, sc, face, &v.mesh, &s, &err) == 0, "intact head: %s", err.msg);
    printf("intact head: %d strands\n", s.nstrands);
    hr_strands_free(&s);

    /* a NaN (then an infinity) on every scalp, brow and beard vertex: every strand root sees it */
    size_t nb = sizeof(float) * 3 * (size_t)head->nverts;
    float *bad = malloc(nb);
    REQUIRE(bad, "memory");
    const float vals[2] = {NAN, INFINITY};
    for (int q = 0; q < 2; q++) {
        memcpy(bad, head->pos, nb);
        int nset = 0;
        for (int t = 0; t < head->ntris; t++)
            if (head->tri_region[t] & (HM_REGION_SCALP | HM_REGION_BROW_LEFT | HM_REGION_BROW_RIGHT | HM_REGION_BEARD))
                for (int k = 0; k < 3; k++) { bad[3 * head->tris[3 * t + k] + 1] = vals[q]; nset++; }
        REQUIRE(nset > 0, "no scalp vertices");
        hr_mesh m = v.mesh;
        m.pos = bad;
        int rc = hr_generate(&p, sc, face, &m, &s, &err);
        printf("%s on %d vertex slots: rc %d: %s\n", q ? "inf" : "NaN", nset, rc, rc ? err.msg : "(none)");
        CHECK(rc != 0, "hr_generate accepted a %s head", q ? "inf" : "NaN");
        if (rc == 0) {
            long nonfinite = 0;
            for (long i = 0; i < 3 * s.npoints; i++) nonfinite += !isfinite(s.xyz[i]);
            CHECK(nonfinite == 0, "%ld non-finite coordinates returned", nonfinite);
            hr_strands_free(&s);
        } else
            CHECK(strstr(err.msg, "non-finite") != NULL, "unclear message: %s", err.msg);
    }
    free(bad);
    hr_face_free(face);
    hr_scalp_free(sc);
    hr_head_view_free(&v);
    hm_head_free(head);
    hm_model_free(model);
    return sp_test_result();
}
