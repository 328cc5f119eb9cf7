/* Same bytes for 1 and 2 threads: a scene with every material family (skin sphere, an eye
 * under a refracting cornea, hair strands, a thin sheet, teeth/wet/glossy spheres) under an
 * image environment with a key light is rendered by a 1-thread and a 2-thread device, and every
 * AOV plane must be bytewise identical. Re-rendering on the same device also gives the same
 * bytes, and another seed gives different ones (the test can fail). */
#include <stdio.h>

#include "rt_testutil.h"

/* An eye texture in tu_sphere's uv layout: pupil, iris (darker towards the limbus) and sclera
 * by the angle from the sphere's +z axis (u = 0.75, v = 0.5). */
static rt_texture *iris_texture(sp_err *err)
{
    enum { TW = 64, TH = 32 };
    static float tex[3 * TW * TH];
    for (int y = 0; y < TH; y++)
        for (int x = 0; x < TW; x++) {
            double th = TU_PI * (y + 0.5) / TH, ph = 2 * TU_PI * (x + 0.5) / TW;
            double ang = acos(-sin(th) * sin(ph)); /* z of tu_sphere's normal */
            float *t = tex + 3 * (y * TW + x);
            float iris[3] = {0.20f, 0.10f, 0.05f}, k = (float)(1.0 - 0.5 * ang / 0.42);
            for (int c = 0; c < 3; c++)
                t[c] = ang < 0.12 ? 0.01f : ang < 0.42 ? iris[c] * (k < 0.3f ? 0.3f : k) : 0.75f;
        }
    return rt_texture_new(TW, TH, 3, tex, RT_WRAP_REPEAT, 0, err);
}

static rt_scene *build(rt_device *dev)
{
    sp_err err;
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    REQUIRE(s, "%s", err.msg);
    enum tu_preset types[] = {TU_SKIN, TU_TEETH, TU_WET, TU_GLOSSY};
    for (int i = 0; i < 4; i++) {
        rt_material m = tu_layered(types[i]);
        int mi = rt_scene_add_material(s, &m, &err);
        float c[3] = {-1.5f + 1.0f * (float)i, -0.6f, 0};
        tu_mesh sp = tu_sphere(c, 0.45f, 16, 8);
        tu_add(s, &sp, mi, (uint16_t)(1 + i), 1, sp.pos);
        tu_mesh_free(&sp);
    }
    /* eye: inner eyeball (a Lambert sphere with a painted iris) + cornea */
    rt_material eye = rt_material_default(RT_MAT_DIFFUSE);
    eye.albedo[0] = eye.albedo[1] = eye.albedo[2] = 1.0f;
    eye.albedo_tex = iris_texture(&err);
    REQUIRE(eye.albedo_tex, "%s", err.msg);
    int ei = rt_scene_add_material(s, &eye, &err);
    rt_texture_free(eye.albedo_tex);
    float ec[3] = {0, 0.6f, 0};
    tu_mesh sp = tu_sphere(ec, 0.4f, 24, 12);
    tu_add(s, &sp, ei, 11, 1, NULL);
    tu_mesh_free(&sp);
    rt_material cornea = rt_material_default(RT_MAT_DIELECTRIC);
    int ci = rt_scene_add_material(s, &cornea, &err);
    sp = tu_sphere(ec, 0.43f, 24, 12);
    tu_add(s, &sp, ci, 9, 1, NULL);
    tu_mesh_free(&sp);
    /* thin sheet */
    rt_material thin = rt_material_default(RT_MAT_DIELECTRIC);
    thin.flags |= RT_MATF_THIN;
    int ti = rt_scene_add_material(s, &thin, &err);
    tu_mesh pl = tu_plane_z(0.8f, 0.3f);
    for (int i = 0; i < 4; i++) pl.pos[3 * i] += 1.2f;
    tu_add(s, &pl, ti, 26, 0, NULL);
    tu_mesh_free(&pl);
    /* hair strands */
    rt_material hair = rt_material_default(RT_MAT_HAIR);
    int hi = rt_scene_add_material(s, &hair, &err);
    enum { NS = 40, NP = 8 };
    static float pts[NS * NP * 4];
    int32_t cnt[NS];
    for (int i = 0; i < NS; i++) {
        cnt[i] = NP;
        for (int k = 0; k < NP; k++) {
            float *p = pts + 4 * (i * NP + k);
            p[0] = -1.2f + 0.06f * (float)i + 0.05f * sinf((float)k);
            p[1] = 1.4f - 0.12f * (float)k;
            p[2] = 0.3f + 0.02f * (float)(i % 3);
            p[3] = 0.01f;
        }
    }
    rt_curves_desc cd;
    memset(&cd, 0, sizeof cd);
    cd.num_strands = NS;
    cd.strand_points = cnt;
    cd.points = pts;
    cd.material = hi;
    cd.label = 24;
    REQUIRE(rt_scene_add_curves(s, &cd, &err) >= 0, "%s", err.msg);
    cd.shape = RT_CURVE_FLAT;
    for (int i = 0; i < NS * NP; i++) pts[4 * i + 2] += 0.2f;
    REQUIRE(rt_scene_add_curves(s, &cd, &err) >= 0, "%s", err.msg);
    REQUIRE(rt_scene_commit(s, &err) == 0, "%s", err.msg);
    return s;
}

static rt_frame *render(rt_device *dev, rt_env *env, uint64_t seed)
{
    sp_err err;
    rt_scene *s = build(dev);
    rt_camera cam = tu_camera(40, 32, 28.0f, 4.0f);
    rt_settings st = rt_settings_default();
    st.spp = 6;
    st.seed = seed;
    st.env_rotation_deg = 40;
    st.key_irradiance[0] = st.key_irradiance[1] = st.key_irradiance[2] = 2.0f;
    st.key_dir[0] = 1; st.key_dir[1] = 1; st.key_dir[2] = 1;
    rt_frame *f = rt_frame_new(40, 32, &err);
    REQUIRE(rt_render(s, &cam, env, &st, f, &err) == 0, "%s", err.msg);
    rt_scene_free(s);
    return f;
}

static int same(const rt_frame *a, const rt_frame *b)
{
    size_t n = (size_t)a->width * (size_t)a->height;
    return !memcmp(a->rgb, b->rgb, 3 * n * 4) && !memcmp(a->alpha, b->alpha, n * 4) &&
           !memcmp(a->depth, b->depth, n * 4) && !memcmp(a->normal, b->normal, 3 * n * 4) &&
           !memcmp(a->tmpl, b->tmpl, 3 * n * 4) && !memcmp(a->albedo, b->albedo, 3 * n * 4) &&
           !memcmp(a->label, b->label, n * 2);
}

int main(void)
{
    sp_err err;
    /* a small procedural sky: bright band + gradient */
    enum { W = 64, H = 32 };
    static float sky[3 * W * H];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            float v = 0.2f + (y < 8 ? 1.0f : 0.0f) + (x == 40 && y == 6 ? 200.0f : 0.0f);
            sky[3 * (y * W + x)] = v;
            sky[3 * (y * W + x) + 1] = 0.9f * v;
            sky[3 * (y * W + x) + 2] = 0.8f * v + 0.1f;
        }
    rt_env *env = rt_env_new_image(sky, W, H, &err);
    REQUIRE(env, "%s", err.msg);
    rt_device *d1 = rt_device_new(1, &err), *d2 = rt_device_new(2, &err);
    REQUIRE(d1 && d2, "%s", err.msg);
    rt_frame *a = render(d1, env, 42), *b = render(d2, env, 42), *c = render(d2, env, 42), *e = render(d2, env, 43);
    int s12 = same(a, b), s22 = same(b, c), sdiff = same(a, e);
    double mean = 0;
    int labels[32] = {0};
    for (int i = 0; i < 40 * 32; i++) {
        mean += a->rgb[3 * i + 1];
        labels[a->label[i] & 31]++;
    }
    printf("1 vs 2 threads identical: %d; repeat identical: %d; other seed identical: %d; mean G %.4f; "
           "hair px %d, iris px %d, cornea px %d\n", s12, s22, sdiff, mean / (40 * 32), labels[24], labels[11], labels[9]);
    CHECK(s12, "1 and 2 threads differ");
    CHECK(s22, "re-render differs");
    CHECK(!sdiff, "another seed gave the same image");
    CHECK(labels[24] > 10 && labels[11] > 10, "scene content missing from the label AOV");
    CHECK(labels[9] == 0, "AOV-transparent cornea in label AOV");
    rt_frame_free(a); rt_frame_free(b); rt_frame_free(c); rt_frame_free(e);
    rt_device_free(d1);
    rt_device_free(d2);
    rt_env_free(env);
    return sp_test_result();
}
