/* Golden image: a small analytic scene (a glossy sphere on a diffuse plane, a skin-material
 * sphere, a distant key light and a constant sky) rendered at 48x48 and compared with the
 * stored tests/render/golden/spheres.exr by tolerance in wrong pixels, not bytes: a pixel is
 * wrong when any channel differs by more than 0.05 + 10 % of the reference, and at most 2 % of
 * pixels may be wrong. SPHEAR_UPDATE_GOLDEN=1 rewrites the reference (review the image!). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "rt.h"
#include "rt_testutil.h"
#include "sp_test.h"

static int sphere(rt_scene *sc, float cx, float cy, float cz, float r, int mat, sp_err *err)
{
    enum { NU = 32, NV = 16 };
    float pos[3 * (NU + 1) * (NV + 1)], nrm[3 * (NU + 1) * (NV + 1)];
    uint32_t tri[3 * 2 * NU * NV];
    int nv = 0, nt = 0;
    for (int j = 0; j <= NV; j++)
        for (int i = 0; i <= NU; i++) {
            float th = 3.14159265f * (float)j / NV, ph = 6.2831853f * (float)i / NU;
            float n[3] = {sinf(th) * cosf(ph), cosf(th), sinf(th) * sinf(ph)};
            for (int k = 0; k < 3; k++) nrm[3 * nv + k] = n[k];
            pos[3 * nv] = cx + r * n[0];
            pos[3 * nv + 1] = cy + r * n[1];
            pos[3 * nv + 2] = cz + r * n[2];
            nv++;
        }
    for (int j = 0; j < NV; j++)
        for (int i = 0; i < NU; i++) {
            uint32_t a = (uint32_t)(j * (NU + 1) + i), b = a + 1, c = a + NU + 1, d = c + 1;
            uint32_t t[6] = {a, b, c, b, d, c};
            memcpy(tri + 3 * nt, t, sizeof t);
            nt += 2;
        }
    rt_mesh_desc md = {0};
    md.num_vertices = nv;
    md.num_triangles = nt;
    md.positions = pos;
    md.normals = nrm;
    md.triangles = tri;
    md.material = mat;
    md.label = 1;
    return rt_scene_add_mesh(sc, &md, err) < 0 ? -1 : 0;
}

int main(void)
{
    sp_err err;
    rt_device *dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    rt_scene *sc = rt_scene_new(dev, NULL, &err);
    REQUIRE(sc, "%s", err.msg);
    rt_material glossy = tu_layered(TU_GLOSSY), floor = rt_material_default(RT_MAT_DIFFUSE),
                skin = tu_layered(TU_SKIN);
    glossy.albedo[0] = 0.7f, glossy.albedo[1] = 0.2f, glossy.albedo[2] = 0.1f;
    glossy.roughness = 0.3f;
    floor.albedo[0] = floor.albedo[1] = floor.albedo[2] = 0.5f;
    skin.albedo[0] = 0.6f, skin.albedo[1] = 0.4f, skin.albedo[2] = 0.3f;
    int mg = rt_scene_add_material(sc, &glossy, &err), mf = rt_scene_add_material(sc, &floor, &err),
        ms = rt_scene_add_material(sc, &skin, &err);
    REQUIRE(mg >= 0 && mf >= 0 && ms >= 0, "%s", err.msg);
    REQUIRE(sphere(sc, -0.55f, 0, 0, 0.5f, mg, &err) == 0, "%s", err.msg);
    REQUIRE(sphere(sc, 0.55f, 0, 0, 0.5f, ms, &err) == 0, "%s", err.msg);
    float fp[12] = {-5, -0.5f, -5, 5, -0.5f, -5, 5, -0.5f, 5, -5, -0.5f, 5};
    uint32_t ft[6] = {0, 2, 1, 0, 3, 2};
    rt_mesh_desc fd = {0};
    fd.num_vertices = 4;
    fd.num_triangles = 2;
    fd.positions = fp;
    fd.triangles = ft;
    fd.material = mf;
    fd.label = 2;
    REQUIRE(rt_scene_add_mesh(sc, &fd, &err) >= 0 && rt_scene_commit(sc, &err) == 0, "%s", err.msg);

    /* camera at (0, 0.6, 3) looking at the origin */
    rt_camera cam;
    memset(&cam, 0, sizeof cam);
    cam.width = cam.height = 48;
    cam.fx = cam.fy = 48.0f;
    cam.cx = cam.cy = 24.0f;
    float ex = 0, ey = 0.6f, ez = 3.0f, l = sqrtf(ey * ey + ez * ez);
    float zc[3] = {0, -ey / l, -ez / l}, xc[3] = {1, 0, 0};
    float yc[3] = {zc[1] * xc[2] - zc[2] * xc[1], zc[2] * xc[0] - zc[0] * xc[2], zc[0] * xc[1] - zc[1] * xc[0]};
    const float *rows[3] = {xc, yc, zc};
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) cam.R[r][c] = rows[r][c];
        cam.t[r] = -(rows[r][0] * ex + rows[r][1] * ey + rows[r][2] * ez);
    }
    rt_env *env = rt_env_new_constant(0.4f, 0.5f, 0.6f, &err);
    rt_settings st = rt_settings_default();
    st.spp = 64;
    st.max_depth = 4;
    st.seed = 7;
    st.key_irradiance[0] = st.key_irradiance[1] = st.key_irradiance[2] = 2.0f;
    st.key_dir[0] = 0.5f, st.key_dir[1] = 1.0f, st.key_dir[2] = 0.6f;
    rt_frame *f = rt_frame_new(48, 48, &err);
    REQUIRE(env && f && rt_render(sc, &cam, env, &st, f, &err) == 0, "%s", err.msg);

    char path[4096];
    snprintf(path, sizeof path, "%s/tests/render/golden/spheres.exr",
             sp_test_need_env("SPHEAR_SOURCE_DIR"));
    if (getenv("SPHEAR_UPDATE_GOLDEN")) {
        REQUIRE(img_write_float(path, 48, 48, 3, f->rgb, 0, &err) == 0, "%s", err.msg);
        printf("wrote %s\n", path);
    }
    int w, h, c;
    float *ref;
    REQUIRE(img_read_float(path, &w, &h, &c, &ref, &err) == 0, "%s", err.msg);
    REQUIRE(w == 48 && h == 48 && c >= 3, "golden image size %dx%dx%d", w, h, c);
    int wrong = 0;
    double mean = 0;
    for (int i = 0; i < 48 * 48; i++) {
        int bad = 0;
        for (int k = 0; k < 3; k++) {
            float a = f->rgb[3 * i + k], b = ref[(size_t)c * (size_t)i + (size_t)k];
            mean += a;
            if (fabsf(a - b) > 0.05f + 0.1f * fabsf(b)) bad = 1;
        }
        wrong += bad;
    }
    printf("golden comparison: %d of %d pixels outside tolerance (mean %.4f)\n", wrong, 48 * 48, mean / (48 * 48 * 3));
    CHECK(wrong * 50 <= 48 * 48, "at most 2%% wrong pixels (%d)", wrong);
    CHECK(mean / (48 * 48 * 3) > 0.05, "the image is not black");
    free(ref);
    rt_frame_free(f);
    rt_env_free(env);
    rt_scene_free(sc);
    rt_device_free(dev);
    return sp_test_result();
}
