/* rt_denoise and adaptive sampling on real renders: a skin sphere and a glossy sphere behind a
 * curtain of hair strands, on a diffuse backdrop plane, under a sky with a small bright sun
 * (noisy at low spp). Against a 1024-spp reference:
 * - the denoised 8-spp image has a lower error than the noisy 8-spp one, over the frame and
 *   over the hair pixels alone (hair is denoised too);
 * - at label edges (a 4-neighbour has another label) the denoised error is not above the
 *   noisy one;
 * - only rgb changes; 1-thread, 2-thread and pool-less denoising give the same bytes;
 * Adaptive sampling: noise_threshold 0 gives the same bytes as the default settings (the
 * plain path, checked also by render.test_golden); with a threshold, 1 and 2 threads give the
 * same bytes, background pixels (a constant colour: zero variance) stop at the minimum count
 * and take fewer samples than hair pixels. Errors are in a display-like encoding (sqrt of the
 * linear value) so dark pixels count as they do in 8-bit images. */
#include <stdio.h>

#include "rt_denoise.h"
#include "rt_testutil.h"

enum { W = 64, H = 48, HAIR = 24 };

static rt_scene *build(rt_device *dev)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    REQUIRE(s, "%s", err.msg);
    rt_material skin = tu_layered(TU_SKIN), gl = tu_layered(TU_GLOSSY);
    rt_material back = rt_material_default(RT_MAT_DIFFUSE);
    back.albedo[0] = 0.5f; back.albedo[1] = 0.6f; back.albedo[2] = 0.7f;
    int mi = rt_scene_add_material(s, &skin, &err), gi = rt_scene_add_material(s, &gl, &err);
    int bi = rt_scene_add_material(s, &back, &err);
    float c0[3] = {-0.55f, 0, 0}, c1[3] = {0.6f, -0.1f, 0};
    tu_mesh sp = tu_sphere(c0, 0.5f, 32, 16);
    tu_add(s, &sp, mi, 1, 1, NULL);
    tu_mesh_free(&sp);
    sp = tu_sphere(c1, 0.4f, 32, 16);
    tu_add(s, &sp, gi, 2, 1, NULL);
    tu_mesh_free(&sp);
    tu_mesh pl = tu_plane_z(-0.8f, 1.6f);
    for (int i = 0; i < 4; i++) pl.pos[3 * i + 1] -= 0.9f; /* lower half of the frame */
    tu_add(s, &pl, bi, 3, 0, NULL);
    tu_mesh_free(&pl);
    rt_material hair = rt_material_default(RT_MAT_HAIR);
    hair.eumelanin = 0.3f;
    int hi = rt_scene_add_material(s, &hair, &err);
    enum { NS = 60, NP = 8 };
    static float pts[NS * NP * 4];
    int32_t cnt[NS];
    for (int i = 0; i < NS; i++) {
        cnt[i] = NP;
        for (int k = 0; k < NP; k++) {
            float *p = pts + 4 * (i * NP + k);
            p[0] = -0.9f + 0.03f * (float)i + 0.04f * sinf((float)k + (float)i);
            p[1] = 0.7f - 0.12f * (float)k;
            p[2] = 0.55f + 0.02f * (float)(i % 3);
            p[3] = 0.006f;
        }
    }
    rt_curves_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.num_strands = NS;
    cd.strand_points = cnt;
    cd.points = pts;
    cd.material = hi;
    cd.label = HAIR;
    REQUIRE(rt_scene_add_curves(s, &cd, &err) >= 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    return s;
}

static rt_frame *render(rt_scene *s, const rt_env *env, int spp, float thr, uint64_t seed)
{
    sp_err err;
    rt_camera cam = tu_camera(W, H, 40.0f, 3.0f);
    rt_settings st = rt_settings_default();
    st.spp = spp;
    st.seed = seed;
    st.max_depth = 4;
    st.noise_threshold = thr;
    st.background = RT_BG_COLOR;
    st.bg_color[0] = 0.2f; st.bg_color[1] = 0.25f; st.bg_color[2] = 0.3f;
    rt_frame *f = rt_frame_new(W, H, &err);
    REQUIRE(f, "%s", err.msg);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    return f;
}

static double enc(float v) { return sqrt(v > 0 ? (double)v : 0.0); }

/* Squared display-like error of pixel i against the reference. */
static double pix_se(const rt_frame *a, const rt_frame *ref, size_t i)
{
    double s = 0;
    for (size_t k = 0; k < 3; k++) {
        double d = enc(a->rgb[3 * i + k]) - enc(ref->rgb[3 * i + k]);
        s += d * d;
    }
    return s;
}

static int is_edge(const rt_frame *f, int x, int y)
{
    uint16_t l = f->label[y * W + x];
    return (x > 0 && f->label[y * W + x - 1] != l) || (x < W - 1 && f->label[y * W + x + 1] != l) ||
           (y > 0 && f->label[(y - 1) * W + x] != l) || (y < H - 1 && f->label[(y + 1) * W + x] != l);
}

static rt_frame *copy_frame(const rt_frame *f)
{
    sp_err err;
    rt_frame *c = rt_frame_new(f->width, f->height, &err);
    REQUIRE(c, "%s", err.msg);
    size_t n = (size_t)W * H;
    memcpy(c->rgb, f->rgb, 12 * n); memcpy(c->alpha, f->alpha, 4 * n); memcpy(c->depth, f->depth, 4 * n);
    memcpy(c->normal, f->normal, 12 * n); memcpy(c->tmpl, f->tmpl, 12 * n); memcpy(c->albedo, f->albedo, 12 * n);
    memcpy(c->label, f->label, 2 * n); memcpy(c->variance, f->variance, 4 * n); memcpy(c->samples, f->samples, 4 * n);
    return c;
}

int main(void)
{
    sp_err err;
    enum { EW = 64, EH = 32 };
    static float sky[3 * EW * EH];
    for (int y = 0; y < EH; y++)
        for (int x = 0; x < EW; x++) {
            float v = 0.3f + (y < 10 ? 0.6f : 0.0f) + (x >= 20 && x < 22 && y >= 5 && y < 7 ? 300.0f : 0.0f);
            sky[3 * (y * EW + x)] = v;
            sky[3 * (y * EW + x) + 1] = 0.95f * v;
            sky[3 * (y * EW + x) + 2] = 0.85f * v + 0.05f;
        }
    rt_env *env = rt_env_new_image(sky, EW, EH, &err);
    REQUIRE(env, "%s", err.msg);
    rt_device *d1 = rt_device_new(1, &err), *d2 = rt_device_new(2, &err);
    REQUIRE(d1 && d2, "%s", err.msg);
    rt_scene *s1 = build(d1), *s2 = build(d2);
    size_t n = (size_t)W * H;

    rt_frame *ref = render(s2, env, 1024, 0, 7);
    rt_frame *noisy = render(s2, env, 8, 0, 1);
    rt_frame *dn = copy_frame(noisy);
    rt_dn_params dp = rt_dn_params_default();
    if (getenv("DN_SC")) dp.sigma_color = (float)atof(getenv("DN_SC"));
    if (getenv("DN_NP")) dp.normal_power = (float)atof(getenv("DN_NP"));
    if (getenv("DN_SA")) dp.sigma_albedo = (float)atof(getenv("DN_SA"));
    if (getenv("DN_IT")) dp.iterations = atoi(getenv("DN_IT"));
    REQUIRE(rt_denoise(dn, &dp, d2, &err) == 0, "%s", err.msg);

    double se_n = 0, se_d = 0, sh_n = 0, sh_d = 0, se_en = 0, se_ed = 0;
    int nh = 0, ne = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            size_t i = (size_t)y * W + (size_t)x;
            double a = pix_se(noisy, ref, i), b = pix_se(dn, ref, i);
            se_n += a;
            se_d += b;
            if (ref->label[i] == HAIR) { sh_n += a; sh_d += b; nh++; }
            if (is_edge(ref, x, y)) { se_en += a; se_ed += b; ne++; }
        }
    printf("RMSE (sqrt-encoded) noisy %.4f denoised %.4f; hair (%d px) %.4f -> %.4f; label edges (%d px) "
           "%.4f -> %.4f\n", sqrt(se_n / (3.0 * (double)n)), sqrt(se_d / (3.0 * (double)n)), nh, sqrt(sh_n / (3.0 * nh)),
           sqrt(sh_d / (3.0 * nh)), ne, sqrt(se_en / (3.0 * ne)), sqrt(se_ed / (3.0 * ne)));
    CHECK(nh > 100 && ne > 100, "scene content missing (hair %d px, edges %d px)", nh, ne);
    CHECK(se_d < 0.6 * se_n, "denoising did not lower the error enough (MSE %.5g -> %.5g)", se_n, se_d);
    CHECK(sh_d < 0.8 * sh_n, "hair pixels not denoised (MSE %.5g -> %.5g)", sh_n, sh_d);
    CHECK(se_ed <= se_en, "label-edge pixels got worse (MSE %.5g -> %.5g)", se_en, se_ed);
    /* only rgb changed */
    CHECK(!memcmp(dn->alpha, noisy->alpha, 4 * n) && !memcmp(dn->depth, noisy->depth, 4 * n) &&
          !memcmp(dn->normal, noisy->normal, 12 * n) && !memcmp(dn->tmpl, noisy->tmpl, 12 * n) &&
          !memcmp(dn->albedo, noisy->albedo, 12 * n) && !memcmp(dn->label, noisy->label, 2 * n) &&
          !memcmp(dn->variance, noisy->variance, 4 * n) && !memcmp(dn->samples, noisy->samples, 4 * n),
          "a plane other than rgb changed");
    CHECK(memcmp(dn->rgb, noisy->rgb, 12 * n) != 0, "rgb unchanged");
    /* thread counts */
    rt_frame *dn1 = copy_frame(noisy), *dn0 = copy_frame(noisy);
    REQUIRE(rt_denoise(dn1, NULL, d1, &err) == 0 && rt_denoise(dn0, NULL, NULL, &err) == 0, "%s", err.msg);
    CHECK(!memcmp(dn1->rgb, dn->rgb, 12 * n) && !memcmp(dn0->rgb, dn->rgb, 12 * n),
          "denoised bytes depend on the thread count");

    /* adaptive sampling */
    rt_frame *plain_def = render(s1, env, 32, 0, 3), *plain2 = render(s2, env, 32, 0, 3);
    CHECK(!memcmp(plain_def->rgb, plain2->rgb, 12 * n), "threshold 0: 1 vs 2 threads differ");
    {
        /* threshold 0 through a settings struct that never heard of the field */
        rt_camera cam = tu_camera(W, H, 40.0f, 3.0f);
        rt_settings st = rt_settings_default();
        st.spp = 32; st.seed = 3; st.max_depth = 4;
        st.background = RT_BG_COLOR;
        st.bg_color[0] = 0.2f; st.bg_color[1] = 0.25f; st.bg_color[2] = 0.3f;
        rt_frame *f = rt_frame_new(W, H, &err);
        REQUIRE(rt_render(s2, &cam, env, &st, f, &err) == 0, "%s", err.msg);
        CHECK(!memcmp(f->rgb, plain2->rgb, 12 * n), "default settings differ from threshold 0");
        int all = 1;
        for (size_t i = 0; i < n; i++) all &= f->samples[i] == 32;
        CHECK(all, "threshold 0 did not take spp samples everywhere");
        rt_frame_free(f);
    }
    rt_frame *ad1 = render(s1, env, 64, 0.02f, 3), *ad2 = render(s2, env, 64, 0.02f, 3);
    CHECK(!memcmp(ad1->rgb, ad2->rgb, 12 * n) && !memcmp(ad1->samples, ad2->samples, 4 * n),
          "adaptive: 1 vs 2 threads differ");
    double sb = 0, shair = 0;
    int nb = 0, nhair = 0, bmin = 1, hfull = 0;
    for (size_t i = 0; i < n; i++) {
        if (ad1->alpha[i] == 0) { sb += ad1->samples[i]; nb++; bmin &= ad1->samples[i] == 8; }
        if (ad1->label[i] == HAIR) {
            shair += ad1->samples[i];
            nhair++;
            hfull += ad1->samples[i] >= 32; /* pixels whose samples see hair: >= spp/2 (rt_render.c) */
        }
    }
    /* the label is the centre ray's; a thin strand there can be missed by every sample */
    printf("hair pixels with >= spp/2 samples: %d of %d\n", hfull, nhair);
    CHECK(hfull >= 0.9 * nhair, "only %d of %d hair pixels took spp/2 = 32 samples or more", hfull, nhair);
    printf("adaptive t=0.02 spp<=64: background %.1f samples/px (%d px), hair %.1f samples/px\n", sb / nb, nb,
           shair / nhair);
    CHECK(nb > 50 && nhair > 50, "no background or hair pixels");
    CHECK(bmin, "flat background pixels did not stop at the minimum (8)");
    CHECK(sb / nb < 0.5 * shair / nhair, "flat pixels did not stop earlier than hair pixels");

    rt_frame_free(ref); rt_frame_free(noisy); rt_frame_free(dn); rt_frame_free(dn1); rt_frame_free(dn0);
    rt_frame_free(plain_def); rt_frame_free(plain2); rt_frame_free(ad1); rt_frame_free(ad2);
    rt_scene_free(s1); rt_scene_free(s2);
    rt_device_free(d1); rt_device_free(d2);
    rt_env_free(env);
    return sp_test_result();
}
