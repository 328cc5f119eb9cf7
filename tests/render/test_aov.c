/* AOVs against analytic values, and the camera convention.
 * - a plane facing the camera: depth = camera distance, template coordinates = an affine map of
 *   the analytic ray/plane intersection through the pixel centre, normal +z, albedo from a
 *   texture through the UVs, alpha 1;
 * - a finely tessellated sphere: depth and template coordinates (= position) match the
 *   analytic ray/sphere intersection within the tessellation's sagitta;
 * - projection: with a rotated, translated camera, a tiny triangle around a point placed at
 *   continuous pixel (10.5, 7.5) (the centre of pixel (10, 7)) shows up in the label AOV at
 *   exactly that pixel and nowhere else; rt_camera_project agrees;
 * - AOV_TRANSPARENT surfaces (a cornea-like dielectric) are skipped by depth/label. */
#include <stdio.h>

#include "rt_testutil.h"
#include "sp_math.h"

static rt_device *dev;

static void test_plane(void)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    /* 4x4 texture, each texel its own colour, clamp */
    float tex[4 * 4 * 3];
    for (int i = 0; i < 16; i++) { tex[3 * i] = (float)(i % 4) / 4.0f; tex[3 * i + 1] = (float)(i / 4) / 4.0f; tex[3 * i + 2] = 0.5f; }
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    m.albedo[0] = m.albedo[1] = m.albedo[2] = 1.0f;
    m.albedo_tex = rt_texture_new(4, 4, 3, tex, RT_WRAP_CLAMP, 0, &err);
    REQUIRE(m.albedo_tex, "texture");
    int mi = rt_scene_add_material(s, &m, &err);
    rt_texture_free(m.albedo_tex); /* the scene retains it */
    tu_mesh pl = tu_plane_z(0.0f, 1.5f);
    float attrib[12];
    for (int i = 0; i < 4; i++)
        for (int k = 0; k < 3; k++) attrib[3 * i + k] = 2.0f * pl.pos[3 * i + k] + (float)k;
    tu_add(s, &pl, mi, 3, 0, attrib);
    tu_mesh_free(&pl);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_env *env = rt_env_new_constant(0.5f, 0.5f, 0.5f, &err);
    rt_camera cam = tu_camera(32, 24, 40.0f, 5.0f);
    cam.cx = 15.0f; /* off-centre principal point */
    cam.fy = 44.0f;
    rt_settings st = rt_settings_default();
    st.spp = 4;
    rt_frame *f = rt_frame_new(32, 24, &err);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    double emax_t = 0, emax_d = 0, emax_n = 0, emax_a = 0;
    int n = 0;
    for (int j = 0; j < 24; j++)
        for (int i = 0; i < 32; i++) {
            int p = j * 32 + i;
            /* centre ray hits z = 0 at x = (u - cx)/fx * 5, y = -(v - cy)/fy * 5 (world y up) */
            double x = (i + 0.5 - cam.cx) / cam.fx * 5.0, y = -(j + 0.5 - cam.cy) / cam.fy * 5.0;
            if (fabs(x) > 1.45 || fabs(y) > 1.45) continue;
            n++;
            double t[3] = {2 * x, 2 * y + 1, 2};
            for (int k = 0; k < 3; k++) emax_t = fmax(emax_t, fabs(f->tmpl[3 * p + k] - t[k]));
            emax_d = fmax(emax_d, fabs(f->depth[p] - 5.0));
            emax_n = fmax(emax_n, fabs(f->normal[3 * p + 2] - 1.0));
            CHECK(f->label[p] == 3, "label %d at (%d,%d)", f->label[p], i, j);
            CHECK(f->alpha[p] == 1.0f, "alpha %g", f->alpha[p]);
            /* albedo: texel colour where the whole pixel is well inside a texel */
            double u = (x + 1.5) / 3, v = (y + 1.5) / 3;
            double fu = u * 4 - floor(u * 4), fv = v * 4 - floor(v * 4);
            if (fu > 0.5 - 0.1 && fu < 0.5 + 0.1 && fv > 0.4 && fv < 0.6) {
                int tx = (int)(u * 4), ty = (int)(v * 4);
                emax_a = fmax(emax_a, fabs(f->albedo[3 * p] - tex[3 * (ty * 4 + tx)]));
            }
        }
    printf("plane: %d px, max err tmpl %.2e depth %.2e normal %.2e albedo %.2e\n", n, emax_t, emax_d, emax_n, emax_a);
    CHECK(n > 80, "too few plane pixels");
    CHECK(emax_t < 1e-4, "template coordinates off by %g", emax_t);
    CHECK(emax_d < 1e-5, "depth off by %g", emax_d);
    CHECK(emax_n < 1e-5, "normal off by %g", emax_n);
    CHECK(emax_a < 0.07, "albedo texture off by %g", emax_a);
    CHECK(f->label[0] == 0 && f->depth[0] == 0 && f->alpha[0] == 0, "corner should be background");
    rt_frame_free(f);
    rt_env_free(env);
    rt_scene_free(s);
}

static void test_sphere(void)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    rt_material m = tu_layered(TU_SKIN);
    int mi = rt_scene_add_material(s, &m, &err);
    float c[3] = {0, 0, 0};
    tu_mesh sp = tu_sphere(c, 1.0f, 256, 128);
    tu_add(s, &sp, mi, 1, 1, sp.pos);
    /* a cornea-like clear shell in front, which the AOVs must ignore */
    rt_material cm = rt_material_default(RT_MAT_DIELECTRIC);
    int ci = rt_scene_add_material(s, &cm, &err);
    float cc[3] = {0, 0, 1.5f};
    tu_mesh sh = tu_sphere(cc, 0.3f, 32, 16);
    tu_add(s, &sh, ci, 9, 1, NULL);
    tu_mesh_free(&sh);
    tu_mesh_free(&sp);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_env *env = rt_env_new_constant(1, 1, 1, &err);
    rt_camera cam = tu_camera(32, 32, 40.0f, 4.0f);
    rt_settings st = rt_settings_default();
    st.spp = 2;
    rt_frame *f = rt_frame_new(32, 32, &err);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    double emax_d = 0, emax_t = 0;
    int n = 0, nlabel9 = 0;
    for (int j = 0; j < 32; j++)
        for (int i = 0; i < 32; i++) {
            int p = j * 32 + i;
            if (f->label[p] == 9) nlabel9++;
            double dx = (i + 0.5 - 16) / 40.0, dy = -(j + 0.5 - 16) / 40.0; /* world dir (dx, dy, -1) */
            /* |o + t d|^2 = 1, o = (0,0,4) */
            double a = dx * dx + dy * dy + 1, b = -8, cq = 15, disc = b * b - 4 * a * cq;
            if (disc <= 0.05) continue; /* skip silhouette pixels */
            double t = (-b - sqrt(disc)) / (2 * a);
            double hp[3] = {t * dx, t * dy, 4 - t};
            n++;
            emax_d = fmax(emax_d, fabs(f->depth[p] - t)); /* camera z of the hit = t for this dir */
            for (int k = 0; k < 3; k++) emax_t = fmax(emax_t, fabs(f->tmpl[3 * p + k] - hp[k]));
            CHECK(f->label[p] == 1, "sphere label %d at (%d,%d)", f->label[p], i, j);
        }
    printf("sphere: %d px, max err depth %.2e tmpl %.2e (sagitta %.1e); transparent-shell labels %d\n", n, emax_d,
           emax_t, 1 - cos(TU_PI / 128), nlabel9);
    CHECK(n > 200, "too few sphere pixels");
    CHECK(emax_d < 2e-3, "sphere depth off by %g", emax_d);
    CHECK(emax_t < 2e-3, "sphere template coordinates off by %g", emax_t);
    CHECK(nlabel9 == 0, "AOV-transparent shell appeared in the label AOV (%d px)", nlabel9);
    rt_frame_free(f);
    rt_env_free(env);
    rt_scene_free(s);
}

static void test_projection(void)
{
    sp_err err;
    rt_camera cam;
    memset(&cam, 0, sizeof cam);
    cam.width = 24;
    cam.height = 16;
    cam.fx = 30.0f;
    cam.fy = 33.0f;
    cam.cx = 11.3f;
    cam.cy = 8.7f;
    sp_m3 R = sp_m3_mul(sp_m3_rot_x(0.3f), sp_m3_mul(sp_m3_rot_y(2.5f), sp_m3_rot_z(0.2f)));
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) cam.R[r][c] = R.m[r][c];
    cam.t[0] = 0.2f; cam.t[1] = -0.4f; cam.t[2] = 3.0f;
    /* the world point that projects to (10.5, 7.5) at camera depth 2.5: X = R^T (x_c - t) */
    double z = 2.5, xc[3] = {(10.5 - cam.cx) / cam.fx * z, (7.5 - cam.cy) / cam.fy * z, z};
    sp_v3 xw = sp_m3_apply(sp_m3_transpose(R), sp_v3_make((float)(xc[0] - cam.t[0]), (float)(xc[1] - cam.t[1]),
                                                            (float)(xc[2] - cam.t[2])));
    float P[3] = {xw.x, xw.y, xw.z}, u, v, zz;
    REQUIRE(rt_camera_project(&cam, P, &u, &v, &zz), "point behind camera");
    CHECK(fabsf(u - 10.5f) < 1e-4f && fabsf(v - 7.5f) < 1e-4f, "projected to %g %g", u, v);
    /* tiny triangle (0.2 px across) around P, in the camera's image plane */
    float s = 0.1f * (float)z / cam.fx;
    sp_m3 Rt = sp_m3_transpose(R);
    sp_v3 ex = sp_m3_apply(Rt, sp_v3_make(s, 0, 0)), ey = sp_m3_apply(Rt, sp_v3_make(0, s, 0));
    float pos[9];
    sp_v3 q[3] = {sp_v3_sub(sp_v3_sub(xw, ex), ey), sp_v3_sub(sp_v3_add(xw, ex), ey), sp_v3_add(xw, sp_v3_scale(ey, 1.5f))};
    for (int k = 0; k < 3; k++) { pos[3 * k] = q[k].x; pos[3 * k + 1] = q[k].y; pos[3 * k + 2] = q[k].z; }
    uint32_t tri[3] = {0, 1, 2};
    rt_scene *sc = rt_scene_new(dev, NULL, &err);
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    int mi = rt_scene_add_material(sc, &m, &err);
    rt_mesh_desc d;
    memset(&d, 0, sizeof d);
    d.num_vertices = 3;
    d.num_triangles = 1;
    d.positions = pos;
    d.triangles = tri;
    d.material = mi;
    d.label = 7;
    REQUIRE(rt_scene_add_mesh(sc, &d, &err) >= 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(sc, &err) == 0, "%s", err.msg);
    rt_env *env = rt_env_new_constant(1, 1, 1, &err);
    rt_settings st = rt_settings_default();
    st.spp = 1;
    rt_frame *f = rt_frame_new(24, 16, &err);
    REQUIRE(rt_render(sc, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    int found = 0, elsewhere = 0;
    for (int j = 0; j < 16; j++)
        for (int i = 0; i < 24; i++) {
            if (f->label[j * 24 + i] != 7) continue;
            if (i == 10 && j == 7) found = 1;
            else elsewhere++;
        }
    printf("projection: point at pixel (10,7): found %d, elsewhere %d, depth %.5f (want 2.5)\n", found, elsewhere,
           f->depth[7 * 24 + 10]);
    CHECK(found && !elsewhere, "the projected point's triangle is not exactly at pixel (10,7)");
    CHECK(fabsf(f->depth[7 * 24 + 10] - 2.5f) < 1e-4f, "depth %g", f->depth[7 * 24 + 10]);
    rt_frame_free(f);
    rt_env_free(env);
    rt_scene_free(sc);
}

int main(void)
{
    sp_err err;
    dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    test_plane();
    test_sphere();
    test_projection();
    rt_device_free(dev);
    return sp_test_result();
}
