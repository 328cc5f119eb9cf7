/* test_img: image files through OpenImageIO, written and read back.
 * PNG must round-trip exactly and be byte-deterministic with no time or text chunks; JPEG must
 * round-trip within a small error; EXR/HDR float files within their precision; our OpenEXR-core
 * files must be readable by OpenImageIO; missing, truncated and corrupt files must give errors
 * naming the file; the Blender HDRIs (DWAB EXR) must read as finite HDR values (when they are
 * not installed the test ends with exit code 77, a ctest skip, after the other cases). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exr.h"
#include "img.h"
#include "sp_err.h"
#include "sp_file.h"
#include "sp_paths.h"
#include "sp_rng.h"
#include "sp_test.h"

static const char *dir = "test_out_img";

static char *pth(const char *name)
{
    static char buf[8][4096];
    static int k = 0;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

/* smooth image with some texture: JPEG-friendly */
static void make_u8(uint8_t *p, int w, int h, int ch, uint64_t seed)
{
    sp_rng r = sp_rng_make(seed, 7);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < ch; c++) {
                double v = 127.5 + 100.0 * sin(0.11 * x + 0.7 * c) * cos(0.07 * y) + (sp_rng_f01(&r) - 0.5) * 6.0;
                p[((size_t)y * (size_t)w + (size_t)x) * (size_t)ch + (size_t)c] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
            }
}

/* PNG chunk types present in a file. */
static int png_has_chunk(const char *buf, size_t len, const char *type)
{
    size_t o = 8;
    while (o + 8 <= len) {
        uint32_t n = ((uint32_t)(uint8_t)buf[o] << 24) | ((uint32_t)(uint8_t)buf[o + 1] << 16) |
                     ((uint32_t)(uint8_t)buf[o + 2] << 8) | (uint8_t)buf[o + 3];
        if (!memcmp(buf + o + 4, type, 4)) return 1;
        o += 12 + (size_t)n;
    }
    return 0;
}

static void test_png(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    enum { W = 61, H = 40 };
    for (int ch = 1; ch <= 4; ch++) {
        uint8_t *src = malloc((size_t)W * H * (size_t)ch);
        make_u8(src, W, H, ch, (uint64_t)ch);
        const char *p = pth("rt.png");
        REQUIRE(img_write_u8(p, W, H, ch, src, 0, &err) == 0, "%s", err.msg);
        int w, h, c;
        float *f;
        REQUIRE(img_read_float(p, &w, &h, &c, &f, &err) == 0, "%s", err.msg);
        CHECK(w == W && h == H && c == ch, "png %dx%dx%d", w, h, c);
        size_t bad = 0;
        for (size_t i = 0; i < (size_t)W * H * (size_t)ch; i++) bad += (int)lrintf(f[i] * 255.0f) != src[i];
        CHECK(bad == 0, "png %d ch: %zu values differ", ch, bad);
        free(f);

        /* deterministic bytes, no time stamp or text */
        char *b1, *b2;
        size_t l1, l2;
        REQUIRE(sp_file_read_all(p, &b1, &l1, &err) == 0, "%s", err.msg);
        REQUIRE(img_write_u8(pth("rt2.png"), W, H, ch, src, 0, &err) == 0, "%s", err.msg);
        REQUIRE(sp_file_read_all(pth("rt2.png"), &b2, &l2, &err) == 0, "%s", err.msg);
        CHECK(l1 == l2 && !memcmp(b1, b2, l1), "PNG bytes differ between two writes");
        CHECK(!png_has_chunk(b1, l1, "tIME") && !png_has_chunk(b1, l1, "tEXt") && !png_has_chunk(b1, l1, "zTXt") &&
                  !png_has_chunk(b1, l1, "iTXt"),
              "PNG has time/text chunks");
        free(b1);
        free(b2);
        free(src);
    }
    CHECK(!sp_path_exists(pth("rt.png.tmp")), "temporary file left");
}

static void test_jpeg(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    enum { W = 64, H = 48 };
    uint8_t src[W * H * 3];
    make_u8(src, W, H, 3, 11);
    size_t size_lo = 0, size_hi = 0;
    for (int qi = 0; qi < 2; qi++) {
        int q = qi ? 95 : 40;
        REQUIRE(img_write_u8(pth("rt.jpg"), W, H, 3, src, q, &err) == 0, "%s", err.msg);
        int w, h, c;
        float *f;
        REQUIRE(img_read_float(pth("rt.jpg"), &w, &h, &c, &f, &err) == 0, "%s", err.msg);
        CHECK(w == W && h == H && c == 3, "jpeg %dx%dx%d", w, h, c);
        double mae = 0;
        for (size_t i = 0; i < (size_t)W * H * 3; i++) mae += fabs(f[i] * 255.0 - src[i]);
        mae /= (double)W * H * 3;
        printf("jpeg q%d: mean abs error %.2f levels\n", q, mae);
        CHECK(mae < (q == 95 ? 2.5 : 6.0), "jpeg q%d mean abs error %.2f", q, mae);
        free(f);
        char *b;
        size_t l;
        REQUIRE(sp_file_read_all(pth("rt.jpg"), &b, &l, &err) == 0, "%s", err.msg);
        if (qi) size_hi = l; else size_lo = l;
        free(b);
    }
    CHECK(size_hi > size_lo, "quality is applied (q95 %zu bytes vs q40 %zu)", size_hi, size_lo);
    CHECK(img_write_u8(pth("a.jpg"), W, H, 4, src, 90, &err) == -1, "jpeg with alpha accepted");
    CHECK(img_write_u8(pth("a.bmpx"), W, H, 3, src, 90, &err) == -1 && strstr(err.msg, "a.bmpx"), "%s", err.msg);
}

static void test_float(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    enum { W = 33, H = 17 };
    float src[W * H * 3];
    sp_rng r = sp_rng_make(3, 3);
    for (int i = 0; i < W * H * 3; i++) src[i] = (float)(exp(sp_rng_normal(&r) * 2.0));
    for (int half = 0; half < 2; half++) {
        REQUIRE(img_write_float(pth("f.exr"), W, H, 3, src, half, &err) == 0, "%s", err.msg);
        int w, h, c;
        float *f;
        REQUIRE(img_read_float(pth("f.exr"), &w, &h, &c, &f, &err) == 0, "%s", err.msg);
        CHECK(w == W && h == H && c == 3, "exr dims");
        size_t bad = 0;
        for (int i = 0; i < W * H * 3; i++)
            bad += half ? f[i] != exr_half_to_float(exr_float_to_half(src[i])) : f[i] != src[i];
        CHECK(bad == 0, "exr half=%d: %zu values differ", half, bad);
        free(f);
    }
    REQUIRE(img_write_float(pth("f.hdr"), W, H, 3, src, 0, &err) == 0, "%s", err.msg);
    int w, h, c;
    float *f;
    REQUIRE(img_read_float(pth("f.hdr"), &w, &h, &c, &f, &err) == 0, "%s", err.msg);
    double maxrel = 0;
    for (int p = 0; p < W * H; p++) {
        float m = fmaxf(src[3 * p], fmaxf(src[3 * p + 1], src[3 * p + 2]));
        for (int k = 0; k < 3; k++) {
            double e = fabs(f[3 * p + k] - src[3 * p + k]) / m; /* RGBE: error relative to the max channel */
            if (e > maxrel) maxrel = e;
        }
    }
    printf("hdr: max error relative to pixel max %.4f\n", maxrel);
    CHECK(maxrel < 1.0 / 128, "RGBE error %g", maxrel);
    free(f);

    /* a file from our OpenEXR-core writer, read by OpenImageIO (channels come sorted: B G R) */
    float R[W * H], G[W * H], B[W * H];
    for (int i = 0; i < W * H; i++) { R[i] = src[3 * i]; G[i] = src[3 * i + 1]; B[i] = src[3 * i + 2]; }
    exr_channel ch[] = {{"R", EXR_T_FLOAT, R}, {"G", EXR_T_FLOAT, G}, {"B", EXR_T_FLOAT, B}};
    REQUIRE(exr_write(pth("core.exr"), W, H, 3, ch, &err) == 0, "%s", err.msg);
    REQUIRE(img_read_float(pth("core.exr"), &w, &h, &c, &f, &err) == 0, "%s", err.msg);
    CHECK(w == W && h == H && c == 3, "core exr via OIIO dims");
    size_t bad = 0;
    for (int i = 0; i < W * H * 3; i++) bad += f[i] != src[i]; /* OIIO orders R,G,B first */
    CHECK(bad == 0, "core EXR read by OIIO: %zu values differ", bad);
    free(f);
}

static void test_errors(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    int w, h, c;
    float *f = NULL;
    CHECK(img_read_float(pth("missing.png"), &w, &h, &c, &f, &err) == -1 && strstr(err.msg, "missing.png"),
          "missing: %s", err.msg);
    printf("missing: %s\n", err.msg);

    enum { W = 50, H = 50 };
    uint8_t src[W * H * 3];
    make_u8(src, W, H, 3, 5);
    const char *names[] = {"t.png", "t.jpg", "t.exr"};
    for (int k = 0; k < 3; k++) {
        const char *p = pth(names[k]);
        if (k == 2) {
            float fl[W * H * 3];
            for (int i = 0; i < W * H * 3; i++) fl[i] = src[i] / 255.0f;
            REQUIRE(img_write_float(p, W, H, 3, fl, 1, &err) == 0, "%s", err.msg);
        } else {
            REQUIRE(img_write_u8(p, W, H, 3, src, 90, &err) == 0, "%s", err.msg);
        }
        char *buf;
        size_t len;
        REQUIRE(sp_file_read_all(p, &buf, &len, &err) == 0, "%s", err.msg);
        char tp[64];
        snprintf(tp, sizeof tp, "trunc_%s", names[k]);
        REQUIRE(sp_file_write_atomic(pth(tp), buf, len / 2, &err) == 0, "%s", err.msg);
        int rc = img_read_float(pth(tp), &w, &h, &c, &f, &err);
        CHECK(rc == -1 && strstr(err.msg, tp), "truncated %s: rc %d %s", names[k], rc, err.msg);
        if (rc == 0) free(f);
        else printf("truncated %s: %s\n", names[k], err.msg);
        /* not an image at all */
        REQUIRE(sp_file_write_atomic(pth(tp), "hello, not an image\n", 20, &err) == 0, "%s", err.msg);
        rc = img_read_float(pth(tp), &w, &h, &c, &f, &err);
        CHECK(rc == -1 && strstr(err.msg, tp), "garbage %s: rc %d %s", names[k], rc, err.msg);
        if (rc == 0) free(f);
        free(buf);
    }
}

/* 1 if run, 0 if skipped (the Blender HDRI is not installed). */
static int test_hdri(void)
{
    const char *p = SP_BLENDER_HDRI_DIR "/forest.exr";
    if (!sp_path_exists(p)) {
        printf("SKIP the Blender HDRI case: %s is missing (install blender-data)\n", p);
        return 0;
    }
    sp_err err = {{0}, SP_ERR_RUNTIME};
    int w, h, c;
    float *f;
    REQUIRE(img_read_float(p, &w, &h, &c, &f, &err) == 0, "%s", err.msg);
    double mean[3] = {0, 0, 0}, mx = 0;
    size_t bad = 0, neg = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
        for (size_t k = 0; k < 3; k++) {
            float v = f[i * (size_t)c + k];
            if (!isfinite(v)) bad++;
            if (v < 0) neg++; /* DWAB is lossy: a few small negative ringing values are real */
            mean[k] += v;
            if (v > mx) mx = v;
        }
    printf("forest.exr via OIIO: %dx%d x%d, mean RGB %.3f %.3f %.3f, max %.2f\n", w, h, c, mean[0] / (w * h),
           mean[1] / (w * h), mean[2] / (w * h), mx);
    CHECK(w == 1024 && h == 512 && c >= 3, "dims %dx%dx%d", w, h, c);
    CHECK(bad == 0, "%zu non-finite values", bad);
    CHECK(neg < (size_t)w * (size_t)h / 100, "%zu negative values", neg);
    CHECK(mx > 1.0, "HDR values above 1 expected (max %g)", mx);
    CHECK(mean[1] > mean[0] * 0.9, "a forest is not red (means %g %g)", mean[0], mean[1]);
    free(f);
    return 1;
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    REQUIRE(sp_mkdirs(dir, &err) == 0, "%s", err.msg);
    test_png();
    test_jpeg();
    test_float();
    test_errors();
    int ran = test_hdri();
    int rc = sp_test_result();
    if (rc == 0 && !ran) {
        printf("SKIP: all other cases passed, the HDRI case did not run (see above)\n");
        return 77;
    }
    return rc;
}
