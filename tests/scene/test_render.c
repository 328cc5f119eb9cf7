/* test_render: appearance maps on the real head through gen/scene and the real renderer.
 * A sample whose missing-tooth selection drops front teeth renders without them (no teeth pixel
 * is nearest, in template coordinates, to a dropped tooth), while the same head with all teeth
 * shows those teeth (so the check can fail) and the kept teeth still show; and the rendered
 * skin darkens from type I to type VI. Needs the model file of the build ($SPHEAR_MODEL, made
 * by the model.build fixture); skips (77) without it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ap.h"
#include "hm.h"
#include "rt.h"
#include "sc_camera.h"
#include "sc_hair.h"
#include "sc_head.h"
#include "sc_surface.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_test.h"
#include "tooth_of.h"

static rt_camera front_camera(const float target[3], float dist, float fov_deg, int size)
{
    rt_camera cam;
    sc_orbit o = {{target[0], target[1], target[2]}, 0.f, 0.f, 0.f, dist, fov_deg, {0.f, 0.f}};
    sc_camera_orbit(&cam, size, size, &o, NULL);
    return cam;
}

static int render(rt_device *dev, const sc_head_desc *d, const rt_camera *cam, const rt_env *env, const rt_settings *st,
                  rt_frame *fr, sp_err *err)
{
    rt_scene *sc = rt_scene_new(dev, NULL, err);
    if (!sc) return -1;
    int rc = sc_add_head(sc, d, err) || rt_scene_commit(sc, err) || rt_render(sc, cam, env, st, fr, err) ? -1 : 0;
    rt_scene_free(sc);
    return rc;
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    const char *mp = sp_test_env("SPHEAR_MODEL", "");
    hm_model *model = NULL;
    if (!*mp || !sp_path_exists(mp)) {
        printf("SKIP: no model file at '%s' (run the model.build fixture)\n", mp);
        return 77;
    }
    REQUIRE(hm_model_load(mp, &model, &err) == 0, "%s", err.msg);
    hm_head *h0 = hm_head_new(model), *h = hm_head_new(model);
    REQUIRE(h0 && h, "oom");
    hm_params hp;
    hm_params_neutral(&hp);
    REQUIRE(hm_eval(model, &hp, h0, &err) == 0, "%s", err.msg);
    ap_surface surf;
    sc_ap_surface(h0, &surf);
    ap_raster *r = NULL;
    REQUIRE(ap_surface_raster(&surf, 128, &r, &err) == 0, "%s", err.msg);

    /* a seed whose selection drops at least one incisor (positions 6..9 of either arch) */
    ap_params p;
    ap_params_default(&p);
    p.resolution = 128;
    p.teeth_missing = 0.3f;
    ap_maps m;
    memset(&m, 0, sizeof m);
    uint8_t drop[HM_N_TEETH];
    int found = 0;
    for (uint64_t seed = 1; seed < 200 && !found; seed++) {
        REQUIRE(ap_generate(&p, seed, r, 2, &m, &err) == 0, "%s", err.msg);
        sc_teeth_missing_of_maps(&m, drop);
        for (int k = 0; k < HM_N_TEETH; k++)
            if (drop[k] && (k % 16) >= 6 && (k % 16) <= 9) found = 1;
    }
    REQUIRE(found, "no seed in 200 dropped an incisor at p = 0.3");

    float w[HM_N_EXPRESSION];
    REQUIRE(hm_expression_preset("laugh", 1.0f, w, &err) == 0, "%s", err.msg);
    memcpy(hp.expression, w, sizeof w);
    REQUIRE(hm_eval(model, &hp, h, &err) == 0, "%s", err.msg);
    float mouth[3] = {0, 0, 0};
    for (int t = 0; t < HM_N_TEETH; t++)
        for (int c = 0; c < 3; c++) mouth[c] += h->pos[3 * h->tris[3 * h->tooth_first[t]] + (uint32_t)c] / HM_N_TEETH;

    rt_device *dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_env *env = rt_env_new_constant(1, 1, 1, &err);
    REQUIRE(env, "%s", err.msg);
    const int S = 160;
    rt_camera cam = front_camera(mouth, 0.30f, 14.0f, S);
    rt_settings st = rt_settings_default();
    st.spp = 1;
    rt_frame *fr = rt_frame_new(S, S, &err);
    REQUIRE(fr, "%s", err.msg);
    int hits_kept = 0, hits_dropped = 0;
    for (int pass = 0; pass < 2; pass++) {
        sc_head_desc d = {h, &m, pass ? drop : NULL, NULL, 0, SC_HAIR_BASIS};
        REQUIRE(render(dev, &d, &cam, env, &st, fr, &err) == 0, "%s", err.msg);
        int in_dropped = 0, teeth = 0;
        for (int i = 0; i < S * S; i++) {
            if (fr->label[i] != SP_LABEL_TEETH) continue;
            teeth++;
            int k = tooth_of(h, fr->tmpl + 3 * (size_t)i);
            if (k >= 0 && drop[k]) in_dropped++;
        }
        printf("pass %d (%s): %d teeth pixels, %d on a dropped tooth\n", pass, pass ? "teeth dropped" : "all teeth",
               teeth, in_dropped);
        if (pass == 0) {
            hits_dropped = in_dropped;
            CHECK(teeth > 200, "teeth not visible with the mouth open (%d px)", teeth);
        } else {
            hits_kept = teeth;
            CHECK(in_dropped == 0, "%d pixels show a dropped tooth", in_dropped);
        }
    }
    CHECK(hits_dropped > 50, "the dropped incisors were not visible before dropping them (%d px)", hits_dropped);
    CHECK(hits_kept > 0, "kept teeth vanished too");

    /* rendered face darkens with the type */
    float prev = 1e9f;
    float face[3] = {0.5f * (h0->eye_centre[0][0] + h0->eye_centre[1][0]), 0.5f * (h0->eye_centre[0][1] + h0->eye_centre[1][1]) - 0.04f,
                     0.5f * (h0->eye_centre[0][2] + h0->eye_centre[1][2])};
    rt_camera fc = front_camera(face, 0.6f, 14.0f, 64);
    rt_frame *ff = rt_frame_new(64, 64, &err);
    REQUIRE(ff, "%s", err.msg);
    st.spp = 4;
    for (int t = 1; t <= 6; t++) {
        ap_params q;
        ap_params_default(&q);
        q.resolution = 128;
        const ap_skin_type *band = ap_skin_type_range(t);
        q.melanin = 0.5f * (band->melanin_min + band->melanin_max);
        q.eumelanin = 0.5f * (band->eu_min + band->eu_max);
        REQUIRE(ap_generate(&q, 5, r, 2, &m, &err) == 0, "%s", err.msg);
        sc_head_desc d = {h0, &m, NULL, NULL, 0, SC_HAIR_BASIS};
        REQUIRE(render(dev, &d, &fc, env, &st, ff, &err) == 0, "%s", err.msg);
        double y = 0;
        int n = 0;
        for (int i = 0; i < 64 * 64; i++)
            if (ff->label[i] == SP_LABEL_SKIN || ff->label[i] == SP_LABEL_NOSE) {
                y += 0.2126 * ff->rgb[3 * i] + 0.7152 * ff->rgb[3 * i + 1] + 0.0722 * ff->rgb[3 * i + 2];
                n++;
            }
        y /= n ? n : 1;
        printf("type %d: rendered skin luminance %.3f over %d px\n", t, y, n);
        CHECK(n > 500, "face not in view (%d px)", n);
        CHECK(y < prev, "type %d not darker than type %d (%.3f vs %.3f)", t, t - 1, y, (double)prev);
        prev = (float)y;
    }
    rt_frame_free(ff);
    rt_frame_free(fr);
    rt_env_free(env);
    rt_device_free(dev);
    ap_maps_free(&m);
    ap_raster_free(r);
    hm_head_free(h);
    hm_head_free(h0);
    hm_model_free(model);
    return sp_test_result();
}
