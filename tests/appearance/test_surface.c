/* test_surface: an evaluated head as appearance's surface (gen/scene/sc_ap_surface).
 * The kinds cover what appearance textures (face, head and neck, gums and tongue, all 32 teeth,
 * the right eyeball), the beard region is present, the anchors from the registered landmarks
 * sit where a face has them, and the geometry-only anchors (ap_anchors_from_geometry, for models
 * without registered landmarks) agree with them to within a couple of centimetres. Skipped (77)
 * without $SPHEAR_MODEL. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "ap.h"
#include "hm.h"
#include "sc_surface.h"
#include "sp_file.h"
#include "sp_test.h"

static float dist3(const float a[3], const float b[3])
{
    float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrtf(dx * dx + dy * dy + dz * dz);
}

int main(void)
{
    const char *mp = getenv("SPHEAR_MODEL");
    if (!mp || !*mp || !sp_path_exists(mp)) {
        printf("SKIP: no model file ($SPHEAR_MODEL; the model.build fixture makes it)\n");
        return 77;
    }
    sp_err err = {{0}, SP_ERR_RUNTIME};
    hm_model *model = NULL;
    REQUIRE(hm_model_load(mp, &model, &err) == 0, "%s", err.msg);
    hm_head *head = hm_head_new(model);
    REQUIRE(head, "hm_head_new");
    hm_params hp;
    hm_params_neutral(&hp);
    REQUIRE(hm_eval(model, &hp, head, &err) == 0, "%s", err.msg);
    ap_surface s;
    sc_ap_surface(head, &s);
    CHECK(s.ntris == head->ntris && s.nverts == head->nverts, "sizes");
    int count[AP_KIND_COUNT] = {0}, beard = 0, bad = 0;
    for (int f = 0; f < s.ntris; f++) {
        if (s.tri_kind[f] >= AP_KIND_COUNT) { bad++; continue; }
        count[s.tri_kind[f]]++;
        beard += (s.tri_region[f] & AP_REGION_BEARD) != 0;
    }
    CHECK(bad == 0, "%d triangles with a kind past AP_KIND_COUNT", bad);
    CHECK(count[AP_KIND_FACE] > 1000 && count[AP_KIND_HEAD_NECK] > 100 && count[AP_KIND_GUMS_TONGUE] > 100,
          "face %d, head %d, mouth %d triangles", count[AP_KIND_FACE], count[AP_KIND_HEAD_NECK], count[AP_KIND_GUMS_TONGUE]);
    int teeth = 0;
    for (int k = 0; k < AP_N_TEETH; k++) teeth += count[AP_KIND_TOOTH0 + k] > 0;
    CHECK(teeth == AP_N_TEETH, "%d of 32 teeth have triangles", teeth);
    CHECK(count[AP_KIND_EYEBALL_RIGHT] > 0 && count[AP_KIND_EYEBALL_LEFT] > 0, "eyeballs");
    CHECK(beard > 100, "%d beard triangles", beard);

    const ap_anchors *a = &s.anchors;
    float iod = dist3(a->eye[0], a->eye[1]);
    CHECK(iod > 0.05f && iod < 0.08f, "eye centres %.1f mm apart", 1e3 * iod);
    CHECK(a->eye[0][0] < 0 && a->eye[1][0] > 0, "eye [0] is the subject's right (-x)");
    CHECK(a->nose_tip[2] > a->eye[0][2] && a->nose_tip[1] < a->eye[0][1], "nose tip in front of and below the eyes");
    CHECK(a->chin[1] < a->lip_centre[1] && a->lip_centre[1] < a->nose_tip[1] && a->forehead[1] > a->eye[0][1],
          "forehead, eyes, nose, lips, chin from top to bottom");
    ap_anchors g;
    ap_anchors_from_geometry(&s, (const float(*)[3])head->eye_centre, &g);
    float dn = dist3(g.nose_tip, a->nose_tip), dl = dist3(g.lip_centre, a->lip_centre), dc = dist3(g.chin, a->chin);
    float dm = fmaxf(dist3(g.mouth_corner[0], a->mouth_corner[0]), dist3(g.mouth_corner[1], a->mouth_corner[1]));
    printf("%d face triangles, %d beard; anchors from geometry vs landmarks: nose %.1f mm, lips %.1f mm, chin %.1f mm, "
           "mouth corners %.1f mm\n", count[AP_KIND_FACE], beard, 1e3 * dn, 1e3 * dl, 1e3 * dc, 1e3 * dm);
    CHECK(dn < 0.01f, "geometry nose tip %.1f mm off", 1e3 * dn);
    CHECK(dl < 0.02f && dc < 0.025f && dm < 0.025f, "geometry lips/chin/mouth corners off");
    hm_head_free(head);
    hm_model_free(model);
    return sp_test_result();
}
