/* Analytic lights (rt.h rt_light_desc) against closed forms, with direct lighting only
 * (max_depth 1) on a Lambert plane z = 0 seen from above (tu_camera, the 3x3 pixels around the
 * origin):
 * - a rectangle parallel to the plane: radiance = albedo L F, F the point-to-parallel-rectangle
 *   form factor (corner formula, superposed with signs), for MIS, light-only and BSDF-only;
 * - a sphere: albedo L (r/d)^2 cos(beta);
 * - a distant disc of irradiance E at 45 degrees: albedo E cos(45)/pi;
 * - a black rectangle under a white sky blocks its part of the sky: albedo (1 - F) (the
 *   environment's NEE shadow rays see the light, as BSDF rays do);
 * - furnace: a white Lambert sphere inside a sphere light of radiance 1 is 1 everywhere (the
 *   emission found by BSDF paths, many bounces), and camera rays that miss see the light (1)
 *   with alpha 0 and depth 0 (lights are not in the AOVs);
 * - 1 vs 2 threads: the same bytes. */
#include <stdio.h>

#include "rt_testutil.h"

static rt_device *dev;

/* form factor from the origin (normal +z) to [x0,x1] x [y0,y1] at height h, facing down */
static double fc(double X, double Y, double h)
{
    double a = sqrt(h * h + X * X), b = sqrt(h * h + Y * Y);
    return (X / a * atan(Y / a) + Y / b * atan(X / b)) / (2.0 * TU_PI);
}
static double ff_rect(double x0, double x1, double y0, double y1, double h)
{
    return fc(x1, y1, h) - fc(x0, y1, h) - fc(x1, y0, h) + fc(x0, y0, h);
}

static rt_light_desc rect_light(float L)
{
    rt_light_desc d;
    memset(&d, 0, sizeof d);
    d.type = RT_LIGHT_RECT;
    d.radiance[0] = d.radiance[1] = d.radiance[2] = L;
    d.position[0] = 1.0f; d.position[2] = 1.0f;       /* x in [0.5, 1.5], y in [-0.5, 0.5] */
    d.u[0] = 0.5f; d.v[1] = -0.5f;                      /* u x v = -z: faces the plane */
    return d;
}

/* Mean red value of the 3x3 image of the plane under the lights. */
static double render_plane(const rt_light_desc *lights, int n, float env, int strategy, int spp, int threads_dev,
                           float *bytes_out)
{
    sp_err err;
    rt_device *dv = threads_dev ? rt_device_new(threads_dev, &err) : dev;
    REQUIRE(dv, "%s", err.msg);
    rt_scene *s = rt_scene_new(dv, NULL, &err);
    REQUIRE(s, "%s", err.msg);
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    m.albedo[0] = m.albedo[1] = m.albedo[2] = 0.5f;
    int mi = rt_scene_add_material(s, &m, &err);
    tu_mesh pl = tu_plane_z(0.0f, 3.0f);
    tu_add(s, &pl, mi, 1, 0, NULL);
    tu_mesh_free(&pl);
    for (int i = 0; i < n; i++) REQUIRE(rt_scene_add_light(s, &lights[i], &err) == i, "%s", err.msg);
    CHECK(rt_scene_light_count(s) == n, "count");
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_env *e = rt_env_new_constant(env, env, env, &err);
    rt_camera cam = tu_camera(3, 3, 300.0f, 4.0f);
    rt_settings st = rt_settings_default();
    st.spp = spp;
    st.max_depth = 1;
    st.seed = 3;
    st.strategy = (enum rt_strategy)strategy;
    rt_frame *f = rt_frame_new(3, 3, &err);
    REQUIRE(rt_render(s, &cam, e, &st, f, &err) == 0, "%s", err.msg);
    double sum = 0;
    for (int i = 0; i < 9; i++) sum += f->rgb[3 * i];
    if (bytes_out) memcpy(bytes_out, f->rgb, 27 * sizeof(float));
    rt_frame_free(f);
    rt_env_free(e);
    rt_scene_free(s);
    if (threads_dev) rt_device_free(dv);
    return sum / 9.0;
}

static void test_rect(void)
{
    rt_light_desc d = rect_light(2.0f);
    double want = 0.5 * 2.0 * ff_rect(0.5, 1.5, -0.5, 0.5, 1.0);
    const char *names[3] = {"MIS", "light only", "BSDF only"};
    int spp[3] = {1024, 1024, 16384};
    double tol[3] = {0.01, 0.01, 0.03};
    for (int k = 0; k < 3; k++) {
        double got = render_plane(&d, 1, 0.0f, k, spp[k], 0, NULL);
        printf("rect %-10s: %.5f, closed form %.5f (%+.2f %%)\n", names[k], got, want, 100 * (got / want - 1));
        CHECK(fabs(got / want - 1) < tol[k], "rect %s: %g vs %g", names[k], got, want);
    }
    /* one-sided: flipped away from the plane it gives nothing; two-sided it gives the same */
    rt_light_desc f = d;
    f.v[1] = 0.5f;
    double back = render_plane(&f, 1, 0.0f, 0, 64, 0, NULL);
    CHECK(back == 0.0, "one-sided back: %g", back);
    f.two_sided = 1;
    double two = render_plane(&f, 1, 0.0f, 0, 1024, 0, NULL);
    CHECK(fabs(two / want - 1) < 0.01, "two-sided: %g vs %g", two, want);
}

static void test_sphere_distant(void)
{
    rt_light_desc d;
    memset(&d, 0, sizeof d);
    d.type = RT_LIGHT_SPHERE;
    d.radiance[0] = d.radiance[1] = d.radiance[2] = 3.0f;
    d.position[0] = -0.8f; d.position[2] = 1.0f;
    d.radius = 0.3f;
    double dist = sqrt(0.64 + 1.0);
    double want = 0.5 * 3.0 * (0.09 / (dist * dist)) * (1.0 / dist);
    const char *names[3] = {"MIS", "light only", "BSDF only"};
    int spp[3] = {256, 256, 16384};
    double tol[3] = {0.01, 0.01, 0.03};
    for (int k = 0; k < 3; k++) {
        double got = render_plane(&d, 1, 0.0f, k, spp[k], 0, NULL);
        printf("sphere %-10s: %.5f, closed form %.5f (%+.2f %%)\n", names[k], got, want, 100 * (got / want - 1));
        CHECK(fabs(got / want - 1) < tol[k], "sphere %s: %g vs %g", names[k], got, want);
    }
    rt_light_desc s;
    memset(&s, 0, sizeof s);
    s.type = RT_LIGHT_DISTANT;
    s.direction[1] = -1; s.direction[2] = 1; /* clear of the other two */
    s.half_angle_deg = 2.0f; /* wide enough for BSDF sampling to find it */
    float L = rt_light_distant_radiance(3.0f, s.half_angle_deg);
    s.radiance[0] = s.radiance[1] = s.radiance[2] = L;
    /* a uniform disc: E cos = L * integral over the cone of cos(angle to the normal) */
    want = 0.5 * 3.0 * cos(TU_PI / 4) / TU_PI;
    spp[2] = 65536;
    tol[2] = 0.06;
    for (int k = 0; k < 3; k++) {
        double got = render_plane(&s, 1, 0.0f, k, k == 2 ? spp[2] : 64, 0, NULL);
        printf("distant %-10s: %.5f, closed form %.5f (%+.2f %%)\n", names[k], got, want, 100 * (got / want - 1));
        CHECK(fabs(got / want - 1) < tol[k], "distant %s: %g vs %g", names[k], got, want);
    }
    /* all three together, 1 vs 2 threads: the same bytes */
    rt_light_desc all[3] = {rect_light(2.0f), d, s};
    float b1[27], b2[27];
    render_plane(all, 3, 0.2f, 0, 16, 1, b1);
    render_plane(all, 3, 0.2f, 0, 16, 2, b2);
    CHECK(memcmp(b1, b2, sizeof b1) == 0, "1 vs 2 threads differ");
    double sum = render_plane(all, 3, 0.0f, 0, 2048, 0, NULL);
    double parts = 0.5 * 2.0 * ff_rect(0.5, 1.5, -0.5, 0.5, 1.0) + 0.5 * 3.0 * (0.09 / 1.64) / sqrt(1.64) + want;
    printf("three lights: %.5f, sum of closed forms %.5f\n", sum, parts);
    CHECK(fabs(sum / parts - 1) < 0.015, "three lights %g vs %g", sum, parts);
}

static void test_blocks_env(void)
{
    rt_light_desc d = rect_light(0.0f);
    double want = 0.5 * (1.0 - ff_rect(0.5, 1.5, -0.5, 0.5, 1.0));
    for (int k = 0; k < 3; k++) {
        double got = render_plane(&d, 1, 1.0f, k, 4096, 0, NULL);
        printf("black rect under white sky (strategy %d): %.5f, closed form %.5f\n", k, got, want);
        CHECK(fabs(got / want - 1) < 0.01, "blocked sky %d: %g vs %g", k, got, want);
    }
}

static void test_furnace(void)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    m.albedo[0] = m.albedo[1] = m.albedo[2] = 1.0f;
    int mi = rt_scene_add_material(s, &m, &err);
    float c[3] = {0, 0, 0};
    tu_mesh sp = tu_sphere(c, 1.0f, 24, 12);
    tu_add(s, &sp, mi, 5, 0, NULL);
    tu_mesh_free(&sp);
    rt_light_desc d;
    memset(&d, 0, sizeof d);
    d.type = RT_LIGHT_SPHERE;
    d.radiance[0] = d.radiance[1] = d.radiance[2] = 1.0f;
    d.radius = 50.0f;
    REQUIRE(rt_scene_add_light(s, &d, &err) == 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_env *e = rt_env_new_constant(0, 0, 0, &err);
    rt_camera cam = tu_camera(16, 16, 20.0f, 4.0f);
    rt_settings st = rt_settings_default();
    st.spp = 64;
    st.max_depth = 64;
    st.rr_depth = 16;
    rt_frame *f = rt_frame_new(16, 16, &err);
    REQUIRE(rt_render(s, &cam, e, &st, f, &err) == 0, "%s", err.msg);
    double sum = 0, bg = 0;
    int n = 0, nb = 0, bad_aov = 0;
    for (int i = 0; i < 256; i++) {
        if (f->alpha[i] == 1.0f) { sum += f->rgb[3 * i + 1]; n++; }
        if (f->alpha[i] == 0.0f) {
            bg += f->rgb[3 * i + 1];
            nb++;
            if (f->depth[i] != 0 || f->label[i] != 0) bad_aov++;
        }
    }
    printf("furnace in a sphere light: object %.4f (%d px), seen light %.4f (%d px)\n", sum / n, n, bg / nb, nb);
    CHECK(n > 50 && fabs(sum / n - 1) < 0.01, "furnace %g", sum / n);
    CHECK(nb > 20 && fabs(bg / nb - 1) < 1e-6, "light seen by the camera %g", bg / nb);
    CHECK(bad_aov == 0, "%d background pixels with depth/label", bad_aov);
    /* bad input is refused */
    rt_light_desc b = d;
    b.radius = -1;
    CHECK(rt_scene_add_light(s, &b, &err) < 0, "negative radius accepted");
    b = d;
    b.radiance[1] = NAN;
    CHECK(rt_scene_add_light(s, &b, &err) < 0, "NaN radiance accepted");
    b.type = RT_LIGHT_RECT;
    b.radiance[1] = 1;
    CHECK(rt_scene_add_light(s, &b, &err) < 0, "degenerate rectangle accepted");
    rt_scene_clear(s);
    CHECK(rt_scene_light_count(s) == 0, "clear keeps lights");
    rt_frame_free(f);
    rt_env_free(e);
    rt_scene_free(s);
}

int main(void)
{
    sp_err err;
    dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    test_rect();
    test_sphere_distant();
    test_blocks_env();
    test_furnace();
    rt_device_free(dev);
    return sp_test_result();
}
