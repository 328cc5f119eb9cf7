/* Linear curves are straight segments through their points: a kinked strand
 * (-0.5,0,0) -> (0,0.1,0) -> (0.5,0,0) of radius 1 cm, seen from (0,0,2), hides a point behind
 * the middle of its second segment (on the camera ray through (0.25, 0.05, 0)) with its label,
 * and not one behind (0.25, 0.07, 0), two radii off the straight segment; the first segment's
 * midpoint likewise; the depth and label AOVs at the kink see the strand. */
#include <math.h>
#include <string.h>

#include "rt.h"
#include "sp_test.h"

int main(void)
{
    sp_err err;
    rt_device *dev = rt_device_new(1, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_scene *sc = rt_scene_new(dev, NULL, &err);
    REQUIRE(sc, "%s", err.msg);
    rt_material m = rt_material_default(RT_MAT_HAIR);
    int mid = rt_scene_add_material(sc, &m, &err);
    REQUIRE(mid >= 0, "%s", err.msg);
    float pts[12] = {-0.5f, 0, 0, 0.01f, 0, 0.1f, 0, 0.01f, 0.5f, 0, 0, 0.01f};
    int32_t np[1] = {3};
    for (int flat = 0; flat < 2; flat++) {
        rt_scene_clear(sc);
        mid = rt_scene_add_material(sc, &m, &err);
        rt_curves_desc cd = {0};
        cd.num_strands = 1;
        cd.strand_points = np;
        cd.points = pts;
        cd.material = mid;
        cd.label = 24;
        cd.shape = flat ? RT_CURVE_FLAT : RT_CURVE_ROUND;
        cd.basis = RT_CURVE_LINEAR;
        REQUIRE(rt_scene_add_curves(sc, &cd, &err) >= 0 && rt_scene_commit(sc, &err) == 0, "%s", err.msg);
        rt_camera cam;
        memset(&cam, 0, sizeof cam);
        cam.width = cam.height = 64;
        cam.fx = cam.fy = 64;
        cam.cx = 31.5f; /* so the kink projects onto the centre of pixel (31, 28) */
        cam.cy = 31.7f;
        float R[3][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
        memcpy(cam.R, R, sizeof R);
        cam.t[2] = 2;
        uint16_t lab = 0;
        /* C + 1.25 (P - C) for C = (0,0,2): behind P as seen from the camera */
        float behind2[3] = {0.3125f, 0.0625f, -0.5f}, above2[3] = {0.3125f, 0.0875f, -0.5f};
        float behind1[3] = {-0.3125f, 0.0625f, -0.5f};
        CHECK(rt_visibility(sc, &cam, behind2, 1e-4f, &lab) == RT_OCCLUDED && lab == 24,
              "%s: behind the second segment occluded by label 24 (label %u)", flat ? "flat" : "round", lab);
        CHECK(rt_visibility(sc, &cam, above2, 1e-4f, NULL) == RT_VISIBLE,
              "%s: two radii off the straight segment is visible", flat ? "flat" : "round");
        CHECK(rt_visibility(sc, &cam, behind1, 1e-4f, &lab) == RT_OCCLUDED, "%s: first segment", flat ? "flat" : "round");
        rt_env *env = rt_env_new_constant(1, 1, 1, &err);
        rt_settings st = rt_settings_default();
        st.spp = 1;
        rt_frame *f = rt_frame_new(64, 64, &err);
        REQUIRE(env && f && rt_render(sc, &cam, env, &st, f, &err) == 0, "%s", err.msg);
        /* the kink (0, 0.1, 0) projects to (31.5, 28.5): the centre of pixel (31, 28) */
        float dz = f->depth[28 * 64 + 31];
        CHECK(fabsf(dz - 2.0f) < 0.011f, "%s: depth at the kink %.4f (2 +- radius)", flat ? "flat" : "round", dz);
        CHECK(f->label[28 * 64 + 31] == 24, "label AOV at the kink");
        rt_frame_free(f);
        rt_env_free(env);
    }
    rt_scene_free(sc);
    rt_device_free(dev);
    return sp_test_result();
}
