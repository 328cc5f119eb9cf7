/* Textures through UVs: a normal map tilts the shading normal exactly as its tangent-space
 * value says (tangent +u, bitangent +v); a roughness map multiplies the material roughness
 * (roughness 1 x map 0.3 renders as roughness 0.3, map 0.9 renders differently); an albedo map
 * multiplies the albedo AOV. One plane, a camera above it, a constant sky. */
#include <math.h>
#include <string.h>

#include "rt.h"
#include "rt_testutil.h"
#include "sp_test.h"

static rt_frame *render_plane(rt_device *dev, const rt_material *m, sp_err *err)
{
    rt_scene *sc = rt_scene_new(dev, NULL, err);
    if (!sc) return NULL;
    int mid = rt_scene_add_material(sc, m, err);
    float pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    uint32_t tri[6] = {0, 1, 2, 0, 2, 3};
    rt_mesh_desc md = {0};
    md.num_vertices = 4;
    md.num_triangles = 2;
    md.positions = pos;
    md.uvs = uv;
    md.triangles = tri;
    md.material = mid;
    md.label = 1;
    rt_frame *f = NULL;
    if (mid >= 0 && rt_scene_add_mesh(sc, &md, err) >= 0 && rt_scene_commit(sc, err) == 0) {
        rt_camera cam;
        memset(&cam, 0, sizeof cam);
        cam.width = cam.height = 16;
        cam.fx = cam.fy = 16;
        cam.cx = cam.cy = 8;
        /* at (0.3, 0, 2) looking down -z: x_c = +x, y_c = -y, z_c = -z */
        float R[3][3] = {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
        memcpy(cam.R, R, sizeof R);
        cam.t[0] = -0.3f;
        cam.t[1] = 0;
        cam.t[2] = 2;
        rt_env *env = rt_env_new_constant(0.5f, 0.5f, 0.5f, err);
        rt_settings st = rt_settings_default();
        st.spp = 8;
        st.max_depth = 2;
        st.seed = 3;
        st.key_irradiance[0] = st.key_irradiance[1] = st.key_irradiance[2] = 3;
        st.key_dir[0] = -0.4f, st.key_dir[1] = 0.1f, st.key_dir[2] = 1;
        f = rt_frame_new(16, 16, err);
        if (f && rt_render(sc, &cam, env, &st, f, err)) {
            rt_frame_free(f);
            f = NULL;
        }
        rt_env_free(env);
    }
    rt_scene_free(sc);
    return f;
}

int main(void)
{
    sp_err err;
    rt_device *dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);

    /* normal map: tangent-space (sin a, 0, cos a) and (0, sin a, cos a) */
    float a = 0.5f;
    float enc_x[3] = {0.5f + 0.5f * sinf(a), 0.5f, 0.5f + 0.5f * cosf(a)};
    float enc_y[3] = {0.5f, 0.5f + 0.5f * sinf(a), 0.5f + 0.5f * cosf(a)};
    const float *encs[2] = {enc_x, enc_y};
    for (int k = 0; k < 2; k++) {
        rt_texture *nt = rt_texture_new(1, 1, 3, encs[k], RT_WRAP_REPEAT, 0, &err);
        REQUIRE(nt, "texture");
        rt_material m = rt_material_default(RT_MAT_DIFFUSE);
        m.normal_tex = nt;
        m.normal_strength = 1;
        rt_frame *f = render_plane(dev, &m, &err);
        rt_texture_free(nt);
        REQUIRE(f, "%s", err.msg);
        const float *n = f->normal + 3 * (8 * 16 + 8);
        float ex = k == 0 ? sinf(a) : 0, ey = k == 1 ? sinf(a) : 0, ez = cosf(a);
        printf("normal map %s: AOV normal (%.4f %.4f %.4f), expected (%.4f %.4f %.4f)\n", k ? "+v" : "+u",
               n[0], n[1], n[2], ex, ey, ez);
        CHECK(fabsf(n[0] - ex) < 2e-3f && fabsf(n[1] - ey) < 2e-3f && fabsf(n[2] - ez) < 2e-3f,
              "normal map tilt along %s", k ? "+v" : "+u");
        rt_frame_free(f);
    }

    /* roughness map multiplies the material roughness */
    rt_material g = tu_layered(TU_GLOSSY);
    g.roughness = 0.3f;
    rt_frame *ref = render_plane(dev, &g, &err);
    REQUIRE(ref, "%s", err.msg);
    float r03 = 0.3f, r09 = 0.9f;
    rt_texture *t03 = rt_texture_new(1, 1, 1, &r03, RT_WRAP_CLAMP, 0, &err), *t09 = rt_texture_new(1, 1, 1, &r09, RT_WRAP_CLAMP, 0, &err);
    REQUIRE(t03 && t09, "texture");
    g.roughness = 1.0f;
    g.roughness_tex = t03;
    rt_frame *same = render_plane(dev, &g, &err);
    g.roughness_tex = t09;
    rt_frame *other = render_plane(dev, &g, &err);
    REQUIRE(same && other, "%s", err.msg);
    double d_same = 0, d_other = 0;
    for (int i = 0; i < 3 * 256; i++) {
        d_same = fmax(d_same, fabs(same->rgb[i] - ref->rgb[i]));
        d_other = fmax(d_other, fabs(other->rgb[i] - ref->rgb[i]));
    }
    printf("roughness map: max |diff| to the untextured 0.3: %.2e (map 0.3), %.3f (map 0.9)\n", d_same, d_other);
    CHECK(d_same < 1e-4, "roughness 1 x map 0.3 renders as roughness 0.3 (%.2e)", d_same);
    CHECK(d_other > 1e-2, "map 0.9 renders differently (%.3f)", d_other);

    /* albedo map multiplies the albedo AOV */
    float alb[3] = {0.2f, 0.5f, 0.8f};
    rt_texture *ta = rt_texture_new(1, 1, 3, alb, RT_WRAP_REPEAT, 0, &err);
    rt_material d = rt_material_default(RT_MAT_DIFFUSE);
    d.albedo[0] = d.albedo[1] = d.albedo[2] = 0.5f;
    d.albedo_tex = ta;
    rt_frame *fa = render_plane(dev, &d, &err);
    REQUIRE(fa, "%s", err.msg);
    const float *av = fa->albedo + 3 * (8 * 16 + 8);
    CHECK(fabsf(av[0] - 0.1f) < 1e-4f && fabsf(av[1] - 0.25f) < 1e-4f && fabsf(av[2] - 0.4f) < 1e-4f,
          "albedo AOV = material x map: %.4f %.4f %.4f", av[0], av[1], av[2]);
    rt_texture_free(t03);
    rt_texture_free(t09);
    rt_texture_free(ta);
    rt_frame_free(ref);
    rt_frame_free(same);
    rt_frame_free(other);
    rt_frame_free(fa);
    rt_device_free(dev);
    return sp_test_result();
}
