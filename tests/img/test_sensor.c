/* img_sensor (image/img_sensor.h) against its stated models:
 * - white balance: a grey surface lit by a black body of temperature K, white-balanced at K,
 *   is neutral (R = G = B within 1e-3 relative), for several K; tint > 0 lowers green;
 * - exposure: +1 EV doubles every linear value exactly;
 * - noise: on flat images the measured variance matches shot x + read^2 within statistical
 *   tolerance (5 standard errors), the mean is kept, and the same seed gives the same bytes
 *   (a different seed different ones);
 * - response curves: "linear" is the identity, the others keep mid grey (contrast, flat) or
 *   reach 1 at 4 (filmic) and are monotonic;
 * - JPEG: the round trip decodes to an image of the same size; the error against the input
 *   grows from quality 100 to quality 10; the display transform of the result gives the JPEG's
 *   bytes (col_display_unapply inverts the display). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "img_sensor.h"
#include "sp_cct.h"
#include "sp_test.h"

static void test_white_balance(void)
{
    const float ks[] = {2500, 3200, 4500, 6500, 9000};
    for (int k = 0; k < 5; k++) {
        float light[3];
        sp_cct_rgb(ks[k], light);
        float px[3] = {0.4f * light[0], 0.4f * light[1], 0.4f * light[2]}; /* grey 0.4 */
        img_sensor_white_balance(px, 1, ks[k], 0.0f);
        float m = (px[0] + px[1] + px[2]) / 3;
        CHECK(fabsf(px[0] - m) < 1e-3f * m && fabsf(px[1] - m) < 1e-3f * m && fabsf(px[2] - m) < 1e-3f * m,
              "%g K: balanced grey (%g %g %g) not neutral", ks[k], px[0], px[1], px[2]);
        /* luminance of the light is 1, so the grey keeps its level */
        CHECK(fabsf(m - 0.4f) < 0.02f, "%g K: grey level %g, expected 0.4", ks[k], m);
    }
    /* unbalanced: a warm light stays warm */
    float light[3], px[3];
    sp_cct_rgb(3000, light);
    memcpy(px, light, sizeof px);
    img_sensor_white_balance(px, 1, 6500, 0);
    CHECK(px[0] > 1.3f * px[2], "3000 K light balanced at 6500 K should stay warm (%g %g %g)", px[0], px[1], px[2]);
    float g0[3], g1[3];
    img_sensor_wb_gains(5000, 0, g0);
    img_sensor_wb_gains(5000, 0.2f, g1);
    CHECK(g1[1] / g1[0] < g0[1] / g0[0], "tint > 0 must lower green relative to red (magenta)");
    float off[3] = {0.3f, 0.5f, 0.7f};
    img_sensor_white_balance(off, 1, 0, 0.5f);
    CHECK(off[0] == 0.3f && off[1] == 0.5f && off[2] == 0.7f, "kelvin 0 must be off");
}

static void test_exposure(void)
{
    float px[6] = {0.1f, 0.2f, 0.3f, 1.5f, 0, 7.25f}, ref[6];
    memcpy(ref, px, sizeof px);
    img_sensor_exposure(px, 2, 1.0f);
    for (int i = 0; i < 6; i++) CHECK(px[i] == 2 * ref[i], "+1 EV: %g -> %g", ref[i], px[i]);
    img_sensor_exposure(px, 2, -1.0f);
    for (int i = 0; i < 6; i++) CHECK(px[i] == ref[i], "-1 EV back: %g -> %g", ref[i], px[i]);
}

static void test_noise(void)
{
    enum { N = 200000 };
    float *a = malloc(sizeof(float) * 3 * N), *b = malloc(sizeof(float) * 3 * N);
    REQUIRE(a && b, "oom");
    const float shot = 0.004f, read = 0.01f, levels[] = {0.0f, 0.1f, 0.5f, 2.0f};
    for (int l = 0; l < 4; l++) {
        for (int i = 0; i < 3 * N; i++) a[i] = levels[l];
        img_sensor_noise(a, N, shot, read, 77);
        double s = 0, ss = 0;
        for (int i = 0; i < 3 * N; i++) { s += a[i]; ss += (double)a[i] * a[i]; }
        double n = 3.0 * N, mean = s / n, var = ss / n - mean * mean;
        double want = shot * levels[l] + read * read, se = want * sqrt(2.0 / n);
        printf("noise at %.2f: variance %.6g, model %.6g (se %.2g), mean %.6f\n", levels[l], var, want, se, mean);
        CHECK(fabs(var - want) < 5 * se, "noise at %g: variance %g, model %g", levels[l], var, want);
        CHECK(fabs(mean - levels[l]) < 5 * sqrt(want / n), "noise at %g: mean %g", levels[l], mean);
    }
    for (int i = 0; i < 3 * N; i++) a[i] = b[i] = 0.25f;
    img_sensor_noise(a, N, shot, read, 9);
    img_sensor_noise(b, N, shot, read, 9);
    CHECK(!memcmp(a, b, sizeof(float) * 3 * N), "same seed, different noise");
    for (int i = 0; i < 3 * N; i++) b[i] = 0.25f;
    img_sensor_noise(b, N, shot, read, 10);
    CHECK(memcmp(a, b, sizeof(float) * 3 * N), "different seeds, same noise");
    for (int i = 0; i < 3 * N; i++) b[i] = 0.25f;
    img_sensor_noise(b, N, 0, 0, 9);
    CHECK(b[0] == 0.25f && b[3 * N - 1] == 0.25f, "zero noise must leave the image");
    free(a);
    free(b);
}

static void test_response(void)
{
    CHECK(img_sensor_response_find("linear") == IMG_SN_LINEAR && img_sensor_response_find("filmic") == IMG_SN_FILMIC &&
              img_sensor_response_find("nope") < 0, "curve names");
    for (int c = 0; c < IMG_SN_RESPONSE_COUNT; c++) {
        float prev = -1;
        for (int i = 0; i <= 1000; i++) {
            float y = img_sensor_curve(c, (float)i * 0.01f);
            CHECK(y >= prev, "curve %d not monotonic at %g", c, i * 0.01);
            prev = y;
        }
    }
    CHECK(img_sensor_curve(IMG_SN_LINEAR, 0.37f) == 0.37f, "linear is the identity");
    CHECK(fabsf(img_sensor_curve(IMG_SN_CONTRAST, 0.18f) - 0.18f) < 1e-6f &&
              fabsf(img_sensor_curve(IMG_SN_FLAT, 0.18f) - 0.18f) < 1e-6f, "mid grey kept");
    CHECK(img_sensor_curve(IMG_SN_CONTRAST, 0.05f) < 0.05f && img_sensor_curve(IMG_SN_FLAT, 0.05f) > 0.05f,
          "contrast darkens, flat lifts the shadows");
    CHECK(fabsf(img_sensor_curve(IMG_SN_FILMIC, 4.0f) - 1.0f) < 1e-6f, "filmic: 4 -> 1");
}

static double jpeg_error(const col_display *d, const float *src, int w, int h, int q)
{
    size_t n = (size_t)w * (size_t)h;
    float *x = malloc(sizeof(float) * 3 * n);
    uint8_t *a = malloc(3 * n), *b = malloc(3 * n);
    REQUIRE(x && a && b, "oom");
    memcpy(x, src, sizeof(float) * 3 * n);
    sp_err err;
    REQUIRE(img_sensor_jpeg(d, x, w, h, q, &err) == 0, "jpeg q %d: %s", q, err.msg);
    col_display_apply(d, src, NULL, w * h, a);
    col_display_apply(d, x, NULL, w * h, b);
    double e = 0;
    for (size_t i = 0; i < 3 * n; i++) e += fabs((double)a[i] - (double)b[i]);
    free(x);
    free(a);
    free(b);
    return e / (double)(3 * n);
}

static void test_jpeg(void)
{
    enum { W = 64, H = 48 };
    float *img = malloc(sizeof(float) * 3 * W * H);
    REQUIRE(img, "oom");
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            float *p = img + 3 * (j * W + i);
            float ck = ((i / 4 + j / 4) & 1) ? 0.3f : 0.0f; /* grey edges: ringing */
            p[0] = 0.4f * (float)i / W + ck;
            p[1] = 0.05f + ck;
            p[2] = 0.4f * (float)j / H + ck;
        }
    sp_err err;
    col_display *d = col_display_new("srgb", &err);
    REQUIRE(d, "%s", err.msg);
    double e100 = jpeg_error(d, img, W, H, 100), e50 = jpeg_error(d, img, W, H, 50), e10 = jpeg_error(d, img, W, H, 10);
    printf("jpeg: mean abs error (8-bit) q100 %.3f q50 %.3f q10 %.3f\n", e100, e50, e10);
    CHECK(e100 < e50 && e50 < e10, "JPEG error must grow as quality drops (%g %g %g)", e100, e50, e10);
    CHECK(e100 < 6.0, "q100 error %g too large", e100);
    CHECK(e10 > 2.0 * e100, "q10 error %g not clearly above q100's %g (no artefacts?)", e10, e100);
    /* the display of the round trip is the JPEG's decoded bytes */
    float *x = malloc(sizeof(float) * 3 * W * H);
    uint8_t *px = malloc(3 * W * H), *back = malloc(3 * W * H);
    REQUIRE(x && px && back, "oom");
    col_display_apply(d, img, NULL, W * H, px);
    void *bytes = NULL;
    size_t len = 0;
    float *dec = NULL;
    int dw, dh, dc;
    REQUIRE(img_encode_u8("jpg", W, H, 3, px, 30, &bytes, &len, &err) == 0 &&
                img_decode_float("jpg", bytes, len, &dw, &dh, &dc, &dec, &err) == 0 && dw == W && dh == H && dc == 3,
            "jpeg encode/decode");
    memcpy(x, img, sizeof(float) * 3 * W * H);
    REQUIRE(img_sensor_jpeg(d, x, W, H, 30, &err) == 0, "%s", err.msg);
    col_display_apply(d, x, NULL, W * H, back);
    int bad = 0;
    for (int i = 0; i < 3 * W * H; i++) bad += back[i] != (uint8_t)lrintf(dec[i] * 255.0f);
    CHECK(bad == 0, "%d bytes of the round trip differ from the decoded JPEG", bad);
    CHECK(img_sensor_jpeg(d, x, W, H, 0, &err) != 0, "quality 0 must be refused by img_sensor_jpeg");
    /* the ACES view has an inverse too */
    col_display *da = col_display_new("aces", &err);
    REQUIRE(da, "%s", err.msg);
    double ea = jpeg_error(da, img, W, H, 90);
    CHECK(ea < 8.0, "aces q90 round trip error %g", ea);
    col_display_free(da);
    free(bytes);
    free(dec);
    free(x);
    free(px);
    free(back);
    col_display_free(d);
    free(img);
}

int main(void)
{
    test_white_balance();
    test_exposure();
    test_noise();
    test_response();
    test_jpeg();
    return sp_test_result();
}
