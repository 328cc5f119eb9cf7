/* White furnace: under a uniform white environment (radiance 1), a surface that neither absorbs
 * nor emits looks exactly 1 from every direction, so every pixel of a sphere made of it must be
 * 1 within noise. Holds exactly for Lambert (albedo 1), the smooth refracting and thin
 * dielectrics and the hair fibre without absorption; the layered materials (GGX over a diffuse
 * base) lose a little energy (single-scattering microfacets, Fresnel-weighted base) but must
 * never create any: they are held to [0.80, 1 + noise]. Also a golden value: a grey plane seen
 * under the white sky above it has radiance albedo * 1 (the plane hides the lower hemisphere). */
#include <stdio.h>

#include "rt_testutil.h"

static rt_device *dev;

/* Mean RGB over pixels whose samples all hit the object. */
static void furnace(const rt_material *mat, int curves, double *mean, double *maxdev, int *npx)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    REQUIRE(s, "%s", err.msg);
    int m = rt_scene_add_material(s, mat, &err);
    REQUIRE(m >= 0, "%s", err.msg);
    if (!curves) {
        float c[3] = {0, 0, 0};
        tu_mesh sp = tu_sphere(c, 1.0f, 24, 12);
        tu_add(s, &sp, m, 1, 0, NULL); /* faceted: shading normal = geometric, exact furnace */
        tu_mesh_free(&sp);
    } else {
        /* a few thick round strands across the view */
        enum { NS = 6, NP = 6 };
        float pts[NS * NP * 4];
        int32_t cnt[NS];
        for (int i = 0; i < NS; i++) {
            cnt[i] = NP;
            for (int k = 0; k < NP; k++) {
                float *p = pts + 4 * (i * NP + k);
                p[0] = -1.5f + 3.0f * (float)k / (NP - 1);
                p[1] = -0.9f + 0.36f * (float)i;
                p[2] = 0.1f * (float)(i % 2);
                p[3] = 0.12f;
            }
        }
        rt_curves_desc d;
        memset(&d, 0, sizeof d);
        d.num_strands = NS;
        d.strand_points = cnt;
        d.points = pts;
        d.material = m;
        d.label = 24;
        d.shape = RT_CURVE_ROUND;
        d.basis = RT_CURVE_CATMULL_ROM;
        REQUIRE(rt_scene_add_curves(s, &d, &err) >= 0, "%s", err.msg);
    }
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    rt_env *env = rt_env_new_constant(1, 1, 1, &err);
    rt_camera cam = tu_camera(24, 24, 30.0f, 4.0f);
    rt_settings st = rt_settings_default();
    st.spp = 64;
    st.max_depth = 64;
    st.rr_depth = 8;
    st.seed = 7;
    rt_frame *f = rt_frame_new(24, 24, &err);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    double sum = 0, md = 0;
    int n = 0;
    for (int i = 0; i < 24 * 24; i++) {
        if (f->alpha[i] < 1.0f) continue;
        for (int c = 0; c < 3; c++) {
            sum += f->rgb[3 * i + c];
            double dv = fabs(f->rgb[3 * i + c] - 1.0);
            if (dv > md) md = dv;
        }
        n++;
    }
    *mean = n ? sum / (3.0 * n) : 0;
    *maxdev = md;
    *npx = n;
    rt_frame_free(f);
    rt_env_free(env);
    rt_scene_free(s);
}

static void check_exact(const char *name, rt_material m, int curves)
{
    double mean, md;
    int n;
    furnace(&m, curves, &mean, &md, &n);
    printf("furnace %-18s mean %.4f  max |pixel-1| %.3f over %d px\n", name, mean, md, n);
    CHECK(n > 20, "%s: too few covered pixels (%d)", name, n);
    CHECK(fabs(mean - 1.0) < 0.01, "%s: furnace mean %.4f, expected 1", name, mean);
}

static void check_bounded(const char *name, rt_material m)
{
    double mean, md;
    int n;
    furnace(&m, 0, &mean, &md, &n);
    printf("furnace %-18s mean %.4f (must be in [0.80, 1.01])\n", name, mean);
    CHECK(n > 20, "%s: too few covered pixels (%d)", name, n);
    CHECK(mean <= 1.01 && mean >= 0.80, "%s: furnace mean %.4f outside [0.80, 1.01]", name, mean);
}

int main(void)
{
    sp_err err;
    dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);

    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    m.albedo[0] = m.albedo[1] = m.albedo[2] = 1.0f;
    check_exact("diffuse", m, 0);

    m = rt_material_default(RT_MAT_DIELECTRIC);
    m.ior = 1.5f;
    check_exact("dielectric", m, 0);
    m.flags |= RT_MATF_THIN;
    check_exact("thin dielectric", m, 0);

    m = rt_material_default(RT_MAT_HAIR);
    m.eumelanin = m.pheomelanin = 0.0f;
    check_exact("hair (sigma_a 0)", m, 1);

    enum tu_preset layered[] = {TU_GLOSSY, TU_SKIN, TU_TEETH, TU_WET};
    const char *names[] = {"glossy", "skin", "teeth", "wet"};
    for (int i = 0; i < 4; i++) {
        m = tu_layered(layered[i]);
        m.albedo[0] = m.albedo[1] = m.albedo[2] = 1.0f;
        m.grazing_tint[0] = m.grazing_tint[1] = m.grazing_tint[2] = 1.0f;
        check_bounded(names[i], m);
        m.roughness = 0.05f;
        check_bounded(names[i], m);
    }

    /* golden: grey plane facing the camera under a white sky above it */
    {
        rt_scene *s = rt_scene_new(dev, NULL, &err);
        rt_material g = rt_material_default(RT_MAT_DIFFUSE);
        g.albedo[0] = 0.5f; g.albedo[1] = 0.25f; g.albedo[2] = 0.125f;
        int mi = rt_scene_add_material(s, &g, &err);
        tu_mesh pl = tu_plane_z(0.0f, 1000.0f);
        tu_add(s, &pl, mi, 1, 0, NULL);
        tu_mesh_free(&pl);
        REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
        rt_env *env = rt_env_new_constant(1, 1, 1, &err);
        rt_camera cam = tu_camera(16, 16, 20.0f, 3.0f);
        rt_settings st = rt_settings_default();
        st.spp = 32;
        rt_frame *f = rt_frame_new(16, 16, &err);
        REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
        double sum[3] = {0, 0, 0};
        for (int i = 0; i < 256; i++)
            for (int c = 0; c < 3; c++) sum[c] += f->rgb[3 * i + c] / 256.0;
        printf("plane golden: %.4f %.4f %.4f (expected 0.5 0.25 0.125)\n", sum[0], sum[1], sum[2]);
        for (int c = 0; c < 3; c++)
            CHECK(fabs(sum[c] - g.albedo[c]) < 0.01 * g.albedo[c] + 1e-3, "plane channel %d: %.4f vs %.4f", c,
                  sum[c], g.albedo[c]);
        rt_frame_free(f);
        rt_env_free(env);
        rt_scene_free(s);
    }
    rt_device_free(dev);
    return sp_test_result();
}
