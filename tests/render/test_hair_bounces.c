/* test_hair_bounces: energy accounting of the bounded hair-hair multiple scattering
 * (rt_settings.hair_bounces, docs/render.md "Hair bounces").
 *
 * A dense ball of random round strands under a uniform white environment (radiance 1), seen
 * from a camera: with white fibres (no absorption) every path conserves energy, so every pixel
 * the ball covers is 1 within noise, bounded or not. The hair roulette is unbiased, so with
 * absorbing fibres too (eumelanin 0.3 blonde, 1.3 brown) the bounded result must not exceed 1
 * and must stay within 5 % (the noise of this small render) of the plain path tracer
 * (hair_bounces < 0); the test prints the ratio and the rays per pixel (the saving). The plain
 * path tracer's own furnace is test_furnace. */
#include <stdio.h>

#include "rt_testutil.h"
#include "sp_rng.h"

enum { W = 24, NSTRANDS = 1200, NPTS = 4 };

static rt_device *dev;

static rt_scene *hair_ball(float eumelanin)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    REQUIRE(s, "%s", err.msg);
    rt_material m = rt_material_default(RT_MAT_HAIR);
    m.eumelanin = eumelanin;
    m.pheomelanin = 0;
    int mi = rt_scene_add_material(s, &m, &err);
    REQUIRE(mi >= 0, "%s", err.msg);
    static float pts[NSTRANDS * NPTS * 4];
    static int32_t cnt[NSTRANDS];
    sp_rng r = sp_rng_make(3, 9);
    for (int i = 0; i < NSTRANDS; i++) {
        /* a chord of the unit sphere between two random points on it */
        float a[3], b[3];
        for (int e = 0; e < 2; e++) {
            float z = 2.f * sp_rng_f01(&r) - 1.f, ph = 6.2831853f * sp_rng_f01(&r), q = sqrtf(1.f - z * z);
            float *p = e ? b : a;
            p[0] = q * cosf(ph); p[1] = q * sinf(ph); p[2] = z;
        }
        cnt[i] = NPTS;
        for (int k = 0; k < NPTS; k++) {
            float t = (float)k / (NPTS - 1), *p = pts + 4 * (i * NPTS + k);
            for (int c = 0; c < 3; c++) p[c] = a[c] + t * (b[c] - a[c]);
            p[3] = 0.015f;
        }
    }
    rt_curves_desc d;
    memset(&d, 0, sizeof d);
    d.num_strands = NSTRANDS;
    d.strand_points = cnt;
    d.points = pts;
    d.material = mi;
    d.shape = RT_CURVE_ROUND;
    d.basis = RT_CURVE_LINEAR;
    REQUIRE(rt_scene_add_curves(s, &d, &err) >= 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    return s;
}

/* Mean green radiance over the pixels fully covered by the ball; rays per pixel. */
static double render_mean(rt_scene *s, int hair_bounces, double *rays_per_px)
{
    sp_err err;
    rt_env *env = rt_env_new_constant(1, 1, 1, &err);
    REQUIRE(env, "%s", err.msg);
    rt_camera cam = tu_camera(W, W, 40.0f, 3.0f);
    rt_settings st = rt_settings_default();
    st.spp = 48;
    st.max_depth = 64;
    st.rr_depth = 6;
    st.seed = 5;
    st.hair_bounces = hair_bounces;
    rt_frame *f = rt_frame_new(W, W, &err);
    REQUIRE(f, "%s", err.msg);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    double sum = 0;
    int n = 0;
    for (int i = 0; i < W * W; i++) {
        if (f->alpha[i] < 1.0f) continue;
        sum += f->rgb[3 * i + 1];
        n++;
    }
    REQUIRE(n > W * W / 4, "the ball covers only %d pixels", n);
    *rays_per_px = (double)f->rays / (W * W);
    rt_frame_free(f);
    rt_env_free(env);
    return sum / n;
}

int main(void)
{
    sp_err err;
    dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    const float eus[] = {0.0f, 0.3f, 1.3f};
    for (unsigned k = 0; k < sizeof eus / sizeof *eus; k++) {
        rt_scene *s = hair_ball(eus[k]);
        double ru, rb, rd;
        double unb = render_mean(s, -1, &ru);
        double bnd = render_mean(s, 0, &rb);
        double b1 = render_mean(s, 3, &rd);
        printf("eumelanin %.1f: unbounded %.4f (%.0f rays/px), default K=%d %.4f (%.0f rays/px, ratio %.3f), "
               "K=3 %.4f (%.0f rays/px)\n",
               eus[k], unb, ru, RT_HAIR_BOUNCES_DEFAULT, bnd, rb, bnd / unb, b1, rd);
        CHECK(unb < 1.02 && bnd < 1.02 && b1 < 1.02, "hair created energy: %g %g %g", unb, bnd, b1);
        CHECK(fabs(bnd / unb - 1.0) < 0.05, "bounded hair differs from unbounded by %.1f %%",
              100 * (bnd / unb - 1.0));
        if (eus[k] == 0.0f) {
            CHECK(fabs(unb - 1.0) < 0.02, "white hair ball, unbounded: %g, not 1", unb);
            CHECK(fabs(bnd - 1.0) < 0.02, "white hair ball, bounded: %g, not 1", bnd);
        }
        CHECK(rb < ru, "bounding the hair bounces should trace fewer rays (%g vs %g)", rb, ru);
        rt_scene_free(s);
    }
    rt_device_free(dev);
    return sp_test_result();
}
