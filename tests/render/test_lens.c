/* The thin lens and the shutter rotation of rt_camera (rt.h), measured on the coverage (alpha)
 * of a small square facing the camera:
 * - a square at the focus plane stays as sharp as the pinhole's image (same spatial variance);
 * - one off it is blurred by a disc of the thin-lens circle of confusion,
 *   diameter c = 2 a fx |1/z - 1/z_f| pixels: a uniform disc of radius c/2 adds (c/2)^2/4 to
 *   the variance along each axis;
 * - a rotation about the camera y axis by theta over the shutter streaks the image by
 *   L = fx tan(theta) pixels along x: a uniform segment adds L^2/12 along x, nothing along y;
 * - aperture 0 (with a focus distance set) and zero motion give the pinhole's bytes;
 * - the exact planes (depth, tmpl, label) are identical with and without lens and motion. */
#include <stdio.h>

#include "rt_testutil.h"
#include "sp_math.h"

static rt_device *dev;
static rt_scene *scene;
static rt_env *env;

enum { W = 64, H = 64 };
#define FX 64.0f
#define DIST 4.0f /* camera at z = 4 looking -z */

static void build(float z0, float h)
{
    sp_err err;
    scene = rt_scene_new(dev, NULL, &err);
    REQUIRE(scene, "%s", err.msg);
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    int mi = rt_scene_add_material(scene, &m, &err);
    tu_mesh pl = tu_plane_z(z0, h);
    float attrib[12];
    for (int i = 0; i < 12; i++) attrib[i] = pl.pos[i] * 3.0f + 1.0f;
    tu_add(scene, &pl, mi, 7, 0, attrib);
    tu_mesh_free(&pl);
    REQUIRE(rt_scene_commit(scene, &err) == 0, "%s", err.msg);
    env = rt_env_new_constant(1, 1, 1, &err);
    REQUIRE(env, "%s", err.msg);
}

static rt_frame *render(const rt_camera *cam, int spp)
{
    sp_err err;
    rt_frame *f = rt_frame_new(W, H, &err);
    REQUIRE(f, "%s", err.msg);
    rt_settings st = rt_settings_default();
    st.spp = spp;
    st.max_depth = 1;
    st.seed = 5;
    st.background = RT_BG_COLOR;
    REQUIRE(rt_render(scene, cam, env, &st, f, &err) == 0, "%s", err.msg);
    return f;
}

/* Variance of the alpha image along x and y (pixel centres at +0.5). */
static void moments(const rt_frame *f, double *vx, double *vy)
{
    double s = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double a = f->alpha[j * W + i], x = i + 0.5, y = j + 0.5;
            s += a;
            sx += a * x;
            sy += a * y;
            sxx += a * x * x;
            syy += a * y * y;
        }
    *vx = sxx / s - (sx / s) * (sx / s);
    *vy = syy / s - (sy / s) * (sy / s);
}

static void test_defocus(void)
{
    const float z0 = 2.0f, zc = DIST - z0; /* the square's camera depth: 2 */
    build(z0, 0.12f);
    rt_camera pin = tu_camera(W, H, FX, DIST);
    rt_frame *fp = render(&pin, 256);
    double px, py;
    moments(fp, &px, &py);

    rt_camera focused = pin;
    focused.aperture_radius = 0.25f;
    focused.focus_distance = zc;
    rt_frame *ff = render(&focused, 256);
    double fxv, fyv;
    moments(ff, &fxv, &fyv);
    CHECK(fabs(fxv - px) < 0.08 && fabs(fyv - py) < 0.08,
          "at the focus plane: variance %.3f %.3f vs pinhole %.3f %.3f", fxv, fyv, px, py);

    rt_camera off = pin;
    off.aperture_radius = 0.25f;
    off.focus_distance = 4.0f;
    rt_frame *fo = render(&off, 256);
    double ox, oy;
    moments(fo, &ox, &oy);
    double c = 2.0 * 0.25 * FX * fabs(1.0 / zc - 1.0 / 4.0), want = (c / 2) * (c / 2) / 4.0;
    printf("defocus: CoC %.2f px, added variance x %.3f y %.3f, thin lens %.3f\n", c, ox - px, oy - py, want);
    CHECK(fabs((ox - px) - want) < 0.08 * want && fabs((oy - py) - want) < 0.08 * want,
          "off the focus plane: added variance %.3f %.3f, thin lens formula %.3f", ox - px, oy - py, want);
    /* coverage is kept: the lens moves light, it does not lose it */
    double sa = 0, sb = 0;
    for (int i = 0; i < W * H; i++) { sa += fp->alpha[i]; sb += fo->alpha[i]; }
    CHECK(fabs(sa - sb) < 0.01 * sa, "total coverage %.2f vs %.2f", sb, sa);

    /* exact planes: the pinhole ray through the lens centre */
    rt_camera shake = off;
    shake.motion_rot[1] = 0.05f;
    rt_frame *fs = render(&shake, 4);
    rt_frame *fp4 = render(&pin, 4);
    CHECK(!memcmp(fs->depth, fp4->depth, sizeof(float) * W * H), "depth plane changed by lens/motion");
    CHECK(!memcmp(fs->label, fp4->label, sizeof(uint16_t) * W * H), "label plane changed by lens/motion");
    CHECK(!memcmp(fs->tmpl, fp4->tmpl, sizeof(float) * 3 * W * H), "tmpl plane changed by lens/motion");
    CHECK(memcmp(fs->rgb, fp4->rgb, sizeof(float) * 3 * W * H), "lens/motion did not change the rgb");

    /* aperture 0 (focus set) and zero motion: the pinhole's bytes */
    rt_camera zero = pin;
    zero.focus_distance = 3.0f;
    rt_frame *fz = render(&zero, 4);
    CHECK(!memcmp(fz->rgb, fp4->rgb, sizeof(float) * 3 * W * H) &&
              !memcmp(fz->alpha, fp4->alpha, sizeof(float) * W * H),
          "aperture 0 differs from the pinhole");
    rt_frame_free(fp);
    rt_frame_free(ff);
    rt_frame_free(fo);
    rt_frame_free(fs);
    rt_frame_free(fp4);
    rt_frame_free(fz);
    rt_scene_free(scene);
    rt_env_free(env);
}

static void test_motion(void)
{
    build(2.0f, 0.12f);
    rt_camera pin = tu_camera(W, H, FX, DIST);
    rt_frame *fp = render(&pin, 256);
    double px, py;
    moments(fp, &px, &py);
    const float L = 10.0f;
    rt_camera mv = pin;
    mv.motion_rot[1] = atanf(L / FX);
    rt_frame *fm = render(&mv, 256);
    double mx, my;
    moments(fm, &mx, &my);
    double want = (double)L * L / 12.0;
    printf("motion: streak %.1f px, added variance x %.3f y %.3f, segment %.3f\n", L, mx - px, my - py, want);
    CHECK(fabs((mx - px) - want) < 0.08 * want, "motion: added x variance %.3f, expected %.3f", mx - px, want);
    CHECK(fabs(my - py) < 0.1, "motion: y variance changed by %.3f", my - py);
    rt_frame_free(fp);
    rt_frame_free(fm);
    rt_scene_free(scene);
    rt_env_free(env);
}

int main(void)
{
    sp_err err;
    dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    test_defocus();
    test_motion();
    rt_device_free(dev);
    return sp_test_result();
}
