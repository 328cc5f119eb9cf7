/* rt_visibility cases and the scene's life cycle.
 * Visibility: a point on the front of a sphere is visible; one on its back is occluded by the
 * sphere's label; a point behind a hair strand is occluded with the hair's label (so "hidden by
 * hair" is told from "hidden by the head"); a point inside an AOV-transparent cornea shell is
 * visible; points off-screen or behind the camera are OUTSIDE_FRAME.
 * Life cycle: updating a mesh's positions and recommitting (refit) moves the depth AOV;
 * 300 clear/rebuild cycles keep the resident memory flat; bad input is refused with a message. */
#include <stdio.h>
#include <unistd.h>

#include "rt_testutil.h"

static long rss_kb(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, res = 0;
    if (!f) return 0;
    if (fscanf(f, "%ld %ld", &pages, &res) != 2) res = 0;
    fclose(f);
    return res * (sysconf(_SC_PAGESIZE) / 1024);
}

int main(void)
{
    sp_err err;
    rt_device *dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    rt_material skin = tu_layered(TU_SKIN);
    int mi = rt_scene_add_material(s, &skin, &err);
    float c[3] = {0, 0, 0};
    tu_mesh sp = tu_sphere(c, 1.0f, 48, 24);
    tu_add(s, &sp, mi, 1, 1, NULL);
    /* cornea-like shell around a small "iris" point at (0.7, 0, 1.0) */
    rt_material cm = rt_material_default(RT_MAT_DIELECTRIC);
    int ci = rt_scene_add_material(s, &cm, &err);
    float cc[3] = {0.7f, 0.0f, 1.0f};
    tu_mesh sh = tu_sphere(cc, 0.2f, 16, 8);
    tu_add(s, &sh, ci, 9, 1, NULL);
    tu_mesh_free(&sh);
    /* a hair strand across x = -0.5 in front of the sphere */
    rt_material hm = rt_material_default(RT_MAT_HAIR);
    int hi = rt_scene_add_material(s, &hm, &err);
    float pts[4 * 4] = {-0.5f, -1.0f, 1.5f, 0.03f, -0.5f, -0.3f, 1.5f, 0.03f, -0.5f, 0.3f, 1.5f, 0.03f, -0.5f, 1.0f, 1.5f, 0.03f};
    int32_t cnt[1] = {4};
    rt_curves_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.num_strands = 1;
    cd.strand_points = cnt;
    cd.points = pts;
    cd.material = hi;
    cd.label = 24;
    cd.basis = RT_CURVE_CATMULL_ROM;
    REQUIRE(rt_scene_add_curves(s, &cd, &err) >= 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_camera cam = tu_camera(64, 64, 60.0f, 5.0f);
    uint16_t lab;
    float front[3] = {0, 0, 1.0f}, back[3] = {0, 0, -1.0f}, behind_hair[3] = {-0.6f, 0.0f, 0.8f};
    float in_cornea[3] = {0.7f, 0.0f, 1.0f}, off[3] = {10, 0, 0}, behind_cam[3] = {0, 0, 6};
    enum rt_vis v = rt_visibility(s, &cam, front, 1e-3f, &lab);
    CHECK(v == RT_VISIBLE, "front point: %d (label %d)", v, lab);
    v = rt_visibility(s, &cam, back, 1e-3f, &lab);
    CHECK(v == RT_OCCLUDED && lab == 1, "back point: %d label %d", v, lab);
    v = rt_visibility(s, &cam, behind_hair, 1e-3f, &lab);
    CHECK(v == RT_OCCLUDED && lab == 24, "point behind hair: %d label %d", v, lab);
    v = rt_visibility(s, &cam, in_cornea, 1e-3f, &lab);
    CHECK(v == RT_VISIBLE, "point under the cornea: %d label %d", v, lab);
    v = rt_visibility(s, &cam, off, 1e-3f, &lab);
    CHECK(v == RT_OUTSIDE_FRAME, "off-screen point: %d", v);
    v = rt_visibility(s, &cam, behind_cam, 1e-3f, &lab);
    CHECK(v == RT_OUTSIDE_FRAME, "point behind the camera: %d", v);
    printf("visibility: front/back/hair/cornea/off/behind checked\n");

    /* refit: move the sphere 0.5 towards the camera */
    rt_env *env = rt_env_new_constant(1, 1, 1, &err);
    rt_settings st = rt_settings_default();
    st.spp = 1;
    rt_frame *f = rt_frame_new(64, 64, &err);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    float d0 = f->depth[32 * 64 + 32];
    for (int i = 0; i < sp.nv; i++) sp.pos[3 * i + 2] += 0.5f;
    REQUIRE(rt_scene_update_mesh(s, 0, sp.pos, NULL, &err) == 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    float d1 = f->depth[32 * 64 + 32];
    printf("refit: depth %.4f -> %.4f\n", d0, d1);
    CHECK(fabsf(d0 - d1 - 0.5f) < 2e-3f, "refit did not move the sphere by 0.5 (%.4f -> %.4f)", d0, d1);
    CHECK(rt_scene_update_mesh(s, 2, sp.pos, NULL, &err) != 0, "updating a curve set as a mesh must fail");

    /* bad input */
    rt_mesh_desc bad;
    memset(&bad, 0, sizeof bad);
    uint32_t tri[3] = {0, 1, 5};
    float pos[9] = {0};
    bad.num_vertices = 3;
    bad.num_triangles = 1;
    bad.positions = pos;
    bad.triangles = tri;
    CHECK(rt_scene_add_mesh(s, &bad, &err) < 0 && strstr(err.msg, "vertex 5"), "bad index accepted: %s", err.msg);
    tri[2] = 2;
    bad.material = 99;
    CHECK(rt_scene_add_mesh(s, &bad, &err) < 0 && strstr(err.msg, "material"), "bad material accepted");

    /* memory flat over many samples */
    long r0 = 0;
    for (int it = 0; it < 300; it++) {
        rt_scene_clear(s);
        rt_material m = tu_layered(TU_SKIN);
        float tex[4] = {1, 1, 1, 1};
        m.albedo_tex = rt_texture_new(2, 2, 1, tex, RT_WRAP_REPEAT, 0, &err);
        int k = rt_scene_add_material(s, &m, &err);
        rt_texture_free(m.albedo_tex);
        tu_add(s, &sp, k, 1, 1, sp.pos);
        REQUIRE(rt_scene_add_curves(s, &(rt_curves_desc){.num_strands = 1, .strand_points = cnt, .points = pts,
                                                          .material = k, .label = 24}, &err) >= 0, "%s", err.msg);
        REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
        if (it == 50) r0 = rss_kb();
    }
    long r1 = rss_kb();
    printf("memory: RSS after 50 cycles %ld kB, after 300 %ld kB\n", r0, r1);
#if defined(__SANITIZE_ADDRESS__)
    (void)r0; /* ASan's quarantine holds freed memory; its leak checker covers this build */
#else
    CHECK(r1 - r0 < 2048, "memory grows over scene cycles: %ld -> %ld kB", r0, r1);
#endif
    rt_frame_free(f);
    rt_env_free(env);
    tu_mesh_free(&sp);
    rt_scene_free(s);
    rt_device_free(dev);
    return sp_test_result();
}
