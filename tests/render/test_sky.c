/* rt_sky (Preetham 1999) against its closed form, written out here independently:
 * - the map's zenith texel luminance vs Yz = (4.0453 T - 4.9710) tan(chi) - 0.2155 T + 2.4192;
 * - the luminance of a few texels vs Yz F(theta, gamma) / F(0, theta_s) with the paper's Y
 *   coefficients (Rec.709 -> Y of the written RGB, so the xyY -> RGB path is checked too);
 * - the sun direction from elevation/azimuth in the rt.h lat-long convention, and the
 *   brightest sky texel lying next to it;
 * - the sun's irradiance: redder and weaker at low elevation and high turbidity;
 * - the ground: albedo x (sky + sun irradiance on the horizontal) / pi;
 * - a diffuse plane facing up under the sky env + sun disc light (MIS): albedo (E_sky + E_sun
 *   sin e) / pi within Monte Carlo noise. */
#include <stdio.h>

#include "rt_sky.h"
#include "rt_testutil.h"

static double perez_Y(double T, double theta, double gamma)
{
    double A = 0.1787 * T - 1.4630, B = -0.3554 * T + 0.4275, C = -0.0227 * T + 5.3251,
           D = 0.1206 * T - 2.5771, E = -0.0670 * T + 0.3703;
    double ct = cos(theta) < 0.01 ? 0.01 : cos(theta);
    return (1 + A * exp(B / ct)) * (1 + C * exp(D * gamma) + E * cos(gamma) * cos(gamma));
}
static double lum709(const float *c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

int main(void)
{
    enum { W = 256, H = 128 };
    float *img = malloc(sizeof(float) * 3 * W * H);
    REQUIRE(img, "oom");
    sp_err err;
    rt_sky_params p = {30.0f, 90.0f, 3.0f, 0.3f, 1.0f};
    /* sun direction: elevation 30, azimuth 90 = +x */
    float sd[3];
    rt_sky_sun_dir(&p, sd);
    CHECK(fabs(sd[0] - cos(TU_PI / 6)) < 1e-6 && fabs(sd[1] - 0.5) < 1e-6 && fabs(sd[2]) < 1e-6, "sun dir %g %g %g",
          sd[0], sd[1], sd[2]);
    REQUIRE(rt_sky_image(&p, W, H, img, &err) == 0, "%s", err.msg);
    double T = 3.0, ts = TU_PI / 3; /* zenith angle 60 */
    double chi = (4.0 / 9 - T / 120) * (TU_PI - 2 * ts);
    double Yz = (4.0453 * T - 4.9710) * tan(chi) - 0.2155 * T + 2.4192;
    CHECK(fabs(rt_sky_zenith_luminance(T, ts) - Yz) < 1e-9, "Yz");
    double worst = 0;
    int rows[5] = {0, 10, 30, 50, 63};
    int cols[4] = {0, 64, 150, 200};
    for (int a = 0; a < 5; a++)
        for (int b = 0; b < 4; b++) {
            int j = rows[a], i = cols[b];
            double th = TU_PI * (j + 0.5) / H, ph = 2 * TU_PI * ((i + 0.5) / W - 0.5);
            double d[3] = {sin(ph) * sin(th), cos(th), -cos(ph) * sin(th)};
            double cg = d[0] * sd[0] + d[1] * sd[1] + d[2] * sd[2];
            double want = Yz * perez_Y(T, th, acos(cg > 1 ? 1 : cg)) / perez_Y(T, 0, ts);
            double got = lum709(img + 3 * (j * W + i));
            double rel = fabs(got / want - 1);
            if (rel > worst) worst = rel;
        }
    printf("zenith Yz %.4f kcd/m2, map zenith texel %.4f; worst relative error over 20 texels %.2e\n", Yz,
           lum709(img), worst);
    CHECK(worst < 2e-3, "sky luminance vs Preetham: %g", worst);
    /* the brightest sky texel is next to the sun */
    int bi = 0;
    double bl = -1;
    for (int j = 0; j < H / 2; j++)
        for (int i = 0; i < W; i++)
            if (lum709(img + 3 * (j * W + i)) > bl) { bl = lum709(img + 3 * (j * W + i)); bi = j * W + i; }
    double th = TU_PI * (bi / W + 0.5) / H, ph = 2 * TU_PI * ((bi % W + 0.5) / W - 0.5);
    double cg = sin(ph) * sin(th) * sd[0] + cos(th) * sd[1] - cos(ph) * sin(th) * sd[2];
    printf("brightest texel %.2f deg from the sun\n", acos(cg) * 180 / TU_PI);
    CHECK(acos(cg) < 3.0 * TU_PI / 180, "brightest texel %g deg from the sun", acos(cg) * 180 / TU_PI);
    /* sun irradiance */
    float e30[3], e10[3], e10h[3], eset[3];
    rt_sky_sun_irradiance(&p, e30);
    rt_sky_params q = p;
    q.sun_elevation_deg = 10;
    rt_sky_sun_irradiance(&q, e10);
    q.turbidity = 8;
    rt_sky_sun_irradiance(&q, e10h);
    q.sun_elevation_deg = -2;
    rt_sky_sun_irradiance(&q, eset);
    printf("sun irradiance (klux-ish RGB): 30 deg %.1f %.1f %.1f, 10 deg %.1f %.1f %.1f, 10 deg T8 %.1f %.1f %.1f\n",
           e30[0], e30[1], e30[2], e10[0], e10[1], e10[2], e10h[0], e10h[1], e10h[2]);
    CHECK(e30[1] > 60 && e30[1] < 127.5f, "sun at 30 deg: %g", e30[1]);
    CHECK(e10[1] < e30[1] && e10h[1] < e10[1], "attenuation order");
    CHECK(e10[2] / e10[0] < e30[2] / e30[0] && e30[2] < e30[0], "low sun is redder");
    CHECK(eset[0] == 0 && eset[1] == 0 && eset[2] == 0, "set sun shines");
    /* ground: albedo (E_sky + E_sun sin e) / pi, with E_sky from the map's upper half */
    double esky = 0;
    for (int j = 0; j < H / 2; j++) {
        double t = TU_PI * (j + 0.5) / H;
        for (int i = 0; i < W; i++)
            esky += img[3 * (j * W + i) + 1] * cos(t) * sin(t) * (2 * TU_PI / W) * (TU_PI / H);
    }
    double g = 0.3 * (esky + e30[1] * 0.5) / TU_PI;
    printf("sky irradiance on the horizontal %.2f, sun %.2f; ground radiance %.4f (want %.4f)\n", esky, e30[1] * 0.5,
           img[3 * (W * H - 1) + 1], g);
    CHECK(fabs(img[3 * (W * H - 1) + 1] / g - 1) < 1e-4, "ground");
    /* render: a plane facing +y under the sky env + the sun light */
    rt_device *dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    m.albedo[0] = m.albedo[1] = m.albedo[2] = 0.5f;
    int mi = rt_scene_add_material(s, &m, &err);
    tu_mesh pl = tu_plane_z(0.0f, 100.0f);
    for (int k = 0; k < 4; k++) { /* z = 0 -> y = 0: (x, y, z) -> (x, z, -y), facing +y */
        float y = pl.pos[3 * k + 1];
        pl.pos[3 * k + 1] = pl.pos[3 * k + 2];
        pl.pos[3 * k + 2] = -y;
    }
    tu_add(s, &pl, mi, 1, 0, NULL);
    tu_mesh_free(&pl);
    rt_light_desc sun;
    memset(&sun, 0, sizeof sun);
    sun.type = RT_LIGHT_DISTANT;
    memcpy(sun.direction, sd, sizeof sd);
    sun.half_angle_deg = RT_SKY_SUN_HALF_ANGLE_DEG;
    for (int k = 0; k < 3; k++) sun.radiance[k] = rt_light_distant_radiance(e30[k], sun.half_angle_deg);
    REQUIRE(rt_scene_add_light(s, &sun, &err) == 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_env *env = rt_env_new_image(img, W, H, &err);
    REQUIRE(env, "%s", err.msg);
    rt_camera cam = tu_camera(4, 4, 200.0f, 4.0f); /* looks along -z: tilt it down onto y = 0 */
    /* camera at (0, 4, 0.01) looking straight down: camera z = -world y, x = world x, y = world z */
    memset(cam.R, 0, sizeof cam.R);
    cam.R[0][0] = 1; cam.R[1][2] = 1; cam.R[2][1] = -1;
    cam.t[0] = 0; cam.t[1] = 0; cam.t[2] = 4;
    rt_settings st = rt_settings_default();
    st.spp = 512;
    st.max_depth = 1;
    rt_frame *f = rt_frame_new(4, 4, &err);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    double sum = 0;
    for (int i = 0; i < 16; i++) sum += f->rgb[3 * i + 1];
    sum /= 16;
    double want = 0.5 * (esky + e30[1] * 0.5) / TU_PI;
    printf("plane under sky + sun: %.4f, closed form %.4f (%+.2f %%)\n", sum, want, 100 * (sum / want - 1));
    CHECK(fabs(sum / want - 1) < 0.02, "plane under the sky %g vs %g", sum, want);
    /* bad input */
    rt_sky_params bad = p;
    bad.ground_albedo = 2;
    CHECK(rt_sky_image(&bad, W, H, img, &err) < 0, "albedo 2 accepted");
    rt_frame_free(f);
    rt_env_free(env);
    rt_scene_free(s);
    rt_device_free(dev);
    free(img);
    return sp_test_result();
}
