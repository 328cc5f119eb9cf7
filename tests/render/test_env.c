/* Environment light: orientation convention, importance sampling and MIS.
 * - rt_env_dir / rt_env_st are inverse and follow rt.h's convention (centre = -z, s=0.75 = +x,
 *   row 0 = +y);
 * - sampled directions fall into texels with the frequencies of the luminance * sin(theta)
 *   table (chi-square), and rt_env_pdf agrees with the pdf returned by rt_env_sample;
 * - the solid-angle pdf integrates to 1 over the sphere;
 * - a diffuse sphere under a real HDRI (Blender's forest.exr through img_read_float) converges
 *   to the same image with light sampling only, BSDF sampling only and MIS, and MIS has the
 *   lowest noise (when the HDRI is not installed: exit code 77, a ctest skip, after the other
 *   cases). */
#include <stdio.h>

#include "img.h"
#include "rt_internal.h"
#include "rt_testutil.h"
#include "sp_file.h"
#include "sp_paths.h"
#include "sp_rng.h"

static double chi2_pvalue(double chi2, int dof)
{
    double k = dof, z = (pow(chi2 / k, 1.0 / 3.0) - (1.0 - 2.0 / (9.0 * k))) / sqrt(2.0 / (9.0 * k));
    return 0.5 * erfc(z / sqrt(2.0));
}

static void test_convention(void)
{
    sp_v3 c = rt_env_dir(0.5f, 0.5f), px = rt_env_dir(0.75f, 0.5f), up = rt_env_dir(0.3f, 0.0f);
    CHECK(fabsf(c.z + 1) < 1e-6f, "centre should be -z, got %g %g %g", c.x, c.y, c.z);
    CHECK(fabsf(px.x - 1) < 1e-6f, "s=0.75 should be +x, got %g %g %g", px.x, px.y, px.z);
    CHECK(fabsf(up.y - 1) < 1e-6f, "t=0 should be +y");
    sp_rng r = sp_rng_make(5, 5);
    float maxe = 0;
    for (int i = 0; i < 1000; i++) {
        float s = 0.001f + 0.998f * sp_rng_f01(&r), t = 0.001f + 0.998f * sp_rng_f01(&r), s2, t2;
        rt_env_st(rt_env_dir(s, t), &s2, &t2);
        maxe = fmaxf(maxe, fmaxf(fabsf(s - s2), fabsf(t - t2)));
    }
    CHECK(maxe < 1e-4f, "dir/st round trip error %g", maxe);
}

static void test_sampling(void)
{
    enum { W = 32, H = 16 };
    float img[3 * W * H];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            float v = 0.1f + 0.05f * (float)x + (y == 5 && x == 20 ? 40.0f : 0.0f) + (y == 12 ? 3.0f : 0.0f);
            img[3 * (y * W + x)] = v;
            img[3 * (y * W + x) + 1] = 0.5f * v;
            img[3 * (y * W + x) + 2] = x < 4 ? 0.0f : v;
        }
    sp_err err;
    rt_env *e = rt_env_new_image(img, W, H, &err);
    REQUIRE(e, "%s", err.msg);
    /* pdf integrates to 1 (midpoint rule, fine grid in (s, t)) */
    double integ = 0;
    int G = 512;
    for (int j = 0; j < G; j++)
        for (int i = 0; i < 2 * G; i++) {
            double s = (i + 0.5) / (2 * G), t = (j + 0.5) / G;
            sp_v3 d = rt_env_dir((float)s, (float)t);
            integ += rt_env_pdf(e, d) * 2 * TU_PI * TU_PI * sin(TU_PI * t) / (2.0 * G * G);
        }
    printf("env pdf integral %.5f\n", integ);
    CHECK(fabs(integ - 1.0) < 2e-3, "env pdf integrates to %.5f", integ);
    /* histogram vs table */
    static long cnt[W * H];
    memset(cnt, 0, sizeof cnt);
    const int N = 400000;
    sp_rng r = sp_rng_make(11, 3);
    double maxrel = 0;
    for (int n = 0; n < N; n++) {
        sp_v3 d;
        float pdf;
        float u[4] = {sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r), sp_rng_f01(&r)};
        sp_v3 L = rt_env_sample(e, u, &d, &pdf);
        float s, t;
        rt_env_st(d, &s, &t);
        int x = (int)(s * W), y = (int)(t * H);
        x = x < 0 ? 0 : (x >= W ? W - 1 : x);
        y = y < 0 ? 0 : (y >= H ? H - 1 : y);
        cnt[y * W + x]++;
        float p2 = rt_env_pdf(e, d);
        /* a point on a texel border may round into the neighbour: count, don't fail */
        if (fabs(p2 - pdf) > 1e-3 * fmax(pdf, 1e-12)) maxrel += 1.0 / N;
        sp_v3 L2 = rt_env_lookup(e, d);
        CHECK(L2.x == L.x, "sample radiance differs from lookup");
        if (L2.x != L.x) break;
    }
    double chi2 = 0;
    int dof = -1;
    double lum_total = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const float *c = img + 3 * (y * W + x);
            lum_total += (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]) * sin(TU_PI * (y + 0.5) / H);
        }
    for (int k = 0; k < W * H; k++) {
        double ex = (double)e->tex[k].prob * N;
        if (ex < 5) continue;
        chi2 += ((double)cnt[k] - ex) * ((double)cnt[k] - ex) / ex;
        dof++;
    }
    /* the table itself is luminance * sin(theta) (up to the tiny floor) */
    const float *c = img + 3 * (5 * W + 20);
    double want = (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]) * sin(TU_PI * 5.5 / H) / lum_total;
    double p = chi2_pvalue(chi2, dof);
    printf("env sampling chi2 %.1f dof %d p %.3g; pdf mismatches %.1e of samples; bright texel p %.5f (want %.5f)\n", chi2, dof,
           p, maxrel, e->tex[5 * W + 20].prob, want);
    CHECK(p > 1e-5, "env samples do not follow the table (p %.3g)", p);
    CHECK(maxrel < 1e-3, "rt_env_pdf disagrees with rt_env_sample for %.2e of samples", maxrel);
    CHECK(fabs(e->tex[5 * W + 20].prob - want) < 1e-4 * want + 1e-7, "table is not luminance * sin(theta)");
    rt_env_free(e);
}

static void render_strategy(rt_device *dev, rt_env *env, enum rt_strategy strat, int spp, uint64_t seed, float *out)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    m.albedo[0] = 0.8f; m.albedo[1] = 0.6f; m.albedo[2] = 0.4f;
    int mi = rt_scene_add_material(s, &m, &err);
    float c[3] = {0, 0, 0};
    tu_mesh sp = tu_sphere(c, 1.0f, 32, 16);
    tu_add(s, &sp, mi, 1, 1, NULL);
    tu_mesh_free(&sp);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_camera cam = tu_camera(16, 16, 22.0f, 3.0f);
    rt_settings st = rt_settings_default();
    st.spp = spp;
    st.seed = seed;
    st.max_depth = 1; /* direct light only: the strategies then differ only in env sampling */
    st.strategy = strat;
    st.env_rotation_deg = 30.0f;
    rt_frame *f = rt_frame_new(16, 16, &err);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    for (int i = 0; i < 16 * 16; i++) out[i] = f->alpha[i] == 1.0f ? f->rgb[3 * i + 1] : -1.0f;
    rt_frame_free(f);
    rt_scene_free(s);
}

/* 1 if run, 0 if skipped (the Blender HDRI is not installed). */
static int test_mis(void)
{
    const char *path = SP_BLENDER_HDRI_DIR "/forest.exr";
    if (!sp_path_exists(path)) {
        printf("SKIP the MIS case: %s is missing (install blender-data)\n", path);
        return 0;
    }
    int w, h, ch;
    float *data;
    sp_err err;
    if (img_read_float(path, &w, &h, &ch, &data, &err) != 0) {
        fprintf(stderr, "%s\n", err.msg);
        CHECK(0, "could not read the test HDRI");
        return 1;
    }
    float *rgb = malloc(sizeof(float) * 3 * (size_t)w * (size_t)h);
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++) rgb[3 * i + c] = data[ch * i + (ch >= 3 ? c : 0)];
    free(data);
    rt_env *env = rt_env_new_image(rgb, w, h, &err);
    free(rgb);
    REQUIRE(env, "%s", err.msg);
    rt_device *dev = rt_device_new(2, &err);
    static float img[3][256], ref[256];
    const char *names[3] = {"MIS", "light only", "BSDF only"};
    render_strategy(dev, env, RT_STRATEGY_MIS, 2048, 1, ref);
    double mean_ref = 0;
    int n = 0;
    for (int i = 0; i < 256; i++)
        if (ref[i] >= 0) { mean_ref += ref[i]; n++; }
    mean_ref /= n;
    double rmse[3];
    for (int k = 0; k < 3; k++) {
        render_strategy(dev, env, (enum rt_strategy)k, 1024, 2, img[k]);
        double m = 0, e2 = 0;
        for (int i = 0; i < 256; i++)
            if (ref[i] >= 0) { m += img[k][i]; e2 += (img[k][i] - ref[i]) * (img[k][i] - ref[i]); }
        m /= n;
        rmse[k] = sqrt(e2 / n);
        printf("%s: %dx%d HDRI, sphere mean %.5f vs reference %.5f (rel %.2e), per-pixel RMSE %.4f\n", names[k], w, h,
               m, mean_ref, fabs(m - mean_ref) / mean_ref, rmse[k]);
        CHECK(fabs(m - mean_ref) < 0.015 * mean_ref, "%s mean %.5f differs from reference %.5f", names[k], m, mean_ref);
    }
    CHECK(rmse[0] <= rmse[1] * 1.1 && rmse[0] <= rmse[2] * 1.1,
          "MIS (%.4f) should not be noisier than light (%.4f) or BSDF sampling (%.4f)", rmse[0], rmse[1], rmse[2]);
    rt_device_free(dev);
    rt_env_free(env);
    return 1;
}

int main(void)
{
    test_convention();
    test_sampling();
    int ran = test_mis();
    if (!ran && sp_test_result() == 0) {
        printf("SKIP: all other cases passed, the MIS case did not run (see above)\n");
        return 77;
    }
    return sp_test_result();
}
