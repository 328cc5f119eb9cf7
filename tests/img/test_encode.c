/* test_encode: the in-memory encoders (img_encode_u8, img_encode_float, exr_encode).
 * PNG bytes must decode to exactly the input, EXR-core bytes must read back channel for
 * channel, the same input must give the same bytes, what img_write_* / exr_write put in a file
 * must be exactly the encoded bytes, bad arguments must be errors, and exr_read of a
 * truncated or corrupted file must be an error naming it (never a crash or a hang: the ASan
 * build runs this too). Prints the PNG encode time it measures (no timing assert). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "exr.h"
#include "img.h"
#include "sp_err.h"
#include "sp_file.h"
#include "sp_rng.h"
#include "sp_test.h"

static const char *dir = "test_out_img";

static char *pth(const char *name)
{
    static char buf[4][4096];
    static int k = 0;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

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

/* 1 when the file at path holds exactly bytes[0..len). */
static int file_equals(const char *path, const void *bytes, size_t len)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    char *b;
    size_t l;
    if (sp_file_read_all(path, &b, &l, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 0;
    }
    int eq = l == len && !memcmp(b, bytes, len);
    free(b);
    return eq;
}

static double now(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void test_u8(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    enum { W = 61, H = 40 };
    uint8_t src[W * H * 4];
    for (int ch = 1; ch <= 4; ch++) {
        make_u8(src, W, H, ch, (uint64_t)ch);
        void *b1, *b2;
        size_t l1, l2;
        REQUIRE(img_encode_u8("png", W, H, ch, src, 0, &b1, &l1, &err) == 0, "%s", err.msg);
        int w, h, c;
        float *f;
        REQUIRE(img_decode_float("png", b1, l1, &w, &h, &c, &f, &err) == 0, "%s", err.msg);
        CHECK(w == W && h == H && c == ch, "png decodes as %dx%dx%d", w, h, c);
        size_t bad = 0;
        for (size_t i = 0; i < (size_t)W * H * (size_t)ch; i++) bad += (int)lrintf(f[i] * 255.0f) != src[i];
        CHECK(bad == 0, "png %d ch: %zu values differ", ch, bad);
        free(f);
        REQUIRE(img_encode_u8("png", W, H, ch, src, 0, &b2, &l2, &err) == 0, "%s", err.msg);
        CHECK(l1 == l2 && !memcmp(b1, b2, l1), "png %d ch: two encodes differ", ch);
        REQUIRE(img_write_u8(pth("enc.png"), W, H, ch, src, 0, &err) == 0, "%s", err.msg);
        CHECK(file_equals(pth("enc.png"), b1, l1), "png %d ch: file bytes are not the encoded bytes", ch);
        free(b1);
        free(b2);
    }

    make_u8(src, W, H, 3, 9);
    for (int k = 0; k < 2; k++) {
        const char *type = k ? "jpeg" : "jpg";
        void *b1, *b2;
        size_t l1, l2;
        REQUIRE(img_encode_u8(type, W, H, 3, src, 90, &b1, &l1, &err) == 0, "%s", err.msg);
        REQUIRE(img_encode_u8(type, W, H, 3, src, 90, &b2, &l2, &err) == 0, "%s", err.msg);
        CHECK(l1 == l2 && !memcmp(b1, b2, l1), "%s: two encodes differ", type);
        CHECK(l1 > 2 && ((uint8_t *)b1)[0] == 0xff && ((uint8_t *)b1)[1] == 0xd8, "%s: no JPEG SOI marker", type);
        int w, h, c;
        float *f;
        REQUIRE(img_decode_float("jpg", b1, l1, &w, &h, &c, &f, &err) == 0, "%s", err.msg);
        CHECK(w == W && h == H && c == 3, "jpeg decodes as %dx%dx%d", w, h, c);
        double mae = 0;
        for (size_t i = 0; i < (size_t)W * H * 3; i++) mae += fabs(f[i] * 255.0 - src[i]);
        mae /= (double)W * H * 3;
        CHECK(mae < 3.0, "jpeg q90 mean abs error %.2f", mae);
        free(f);
        REQUIRE(img_write_u8(pth("enc.jpg"), W, H, 3, src, 90, &err) == 0, "%s", err.msg);
        CHECK(file_equals(pth("enc.jpg"), b1, l1), "jpeg: file bytes are not the encoded bytes");
        free(b1);
        free(b2);
    }

    /* bad arguments: errors, nothing allocated */
    void *b = (void *)&err;
    size_t l = 99;
    CHECK(img_encode_u8("bmp", W, H, 3, src, 0, &b, &l, &err) == -1 && strstr(err.msg, "bmp") && !b && !l,
          "bmp accepted: %s", err.msg);
    CHECK(img_encode_u8("jpg", W, H, 4, src, 0, &b, &l, &err) == -1 && strstr(err.msg, "alpha"), "%s", err.msg);
    CHECK(img_encode_u8("png", 0, H, 3, src, 0, &b, &l, &err) == -1, "zero width accepted");
    CHECK(img_encode_u8("png", W, H, 5, src, 0, &b, &l, &err) == -1, "5 channels accepted");
    CHECK(img_encode_u8("jpg", W, H, 3, src, 101, &b, &l, &err) == -1, "quality 101 accepted");
    CHECK(img_write_u8(pth("bad.png"), W, H, 5, src, 0, &err) == -1 && strstr(err.msg, pth("bad.png")),
          "error does not name the file: %s", err.msg);
    CHECK(!sp_path_exists(pth("bad.png")), "a failed write left a file");
    CHECK(img_decode_float("png", "not a png", 9, &(int){0}, &(int){0}, &(int){0}, &(float *){NULL}, &err) == -1,
          "garbage decoded as PNG");
}

static void test_png_speed(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    enum { W = 256, H = 256, N = 10 };
    uint8_t *src = malloc((size_t)W * H * 3);
    REQUIRE(src, "oom");
    make_u8(src, W, H, 3, 21);
    size_t len = 0;
    double t0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_PROCESS_CPUTIME_ID);
    for (int i = 0; i < N; i++) {
        void *b;
        REQUIRE(img_encode_u8("png", W, H, 3, src, 0, &b, &len, &err) == 0, "%s", err.msg);
        free(b);
    }
    double t1 = now(CLOCK_MONOTONIC), c1 = now(CLOCK_PROCESS_CPUTIME_ID);
    printf("img_encode_u8 png %dx%d RGB (encode + decode check): %.2f ms wall, %.2f ms cpu each, %zu bytes\n",
           W, H, (t1 - t0) * 1e3 / N, (c1 - c0) * 1e3 / N, len);
    free(src);
}

static void test_float(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    enum { W = 33, H = 17 };
    float src[W * H * 4];
    sp_rng r = sp_rng_make(3, 3);
    for (int i = 0; i < W * H * 4; i++) src[i] = (float)(exp(sp_rng_normal(&r) * 2.0));
    const char *types[] = {"exr", "exr", "hdr", "tif"};
    const char *files[] = {"enc_h.exr", "enc_f.exr", "enc.hdr", "enc.tif"};
    for (int k = 0; k < 4; k++) {
        int half = k == 0, ch = k == 2 ? 3 : 4;
        void *b1, *b2;
        size_t l1, l2;
        REQUIRE(img_encode_float(types[k], W, H, ch, src, half, &b1, &l1, &err) == 0, "%s", err.msg);
        REQUIRE(img_encode_float(types[k], W, H, ch, src, half, &b2, &l2, &err) == 0, "%s", err.msg);
        CHECK(l1 == l2 && !memcmp(b1, b2, l1), "%s: two encodes differ", files[k]);
        int w, h, c;
        float *f;
        REQUIRE(img_decode_float(types[k], b1, l1, &w, &h, &c, &f, &err) == 0, "%s", err.msg);
        CHECK(w == W && h == H && c == ch, "%s decodes as %dx%dx%d", files[k], w, h, c);
        if (k != 2) { /* EXR and TIFF hold the values (half: rounded to half); RGBE does not */
            size_t bad = 0;
            for (int i = 0; i < W * H * ch; i++)
                bad += half ? f[i] != exr_half_to_float(exr_float_to_half(src[i])) : f[i] != src[i];
            CHECK(bad == 0, "%s: %zu values differ", files[k], bad);
        }
        free(f);
        REQUIRE(img_write_float(pth(files[k]), W, H, ch, src, half, &err) == 0, "%s", err.msg);
        CHECK(file_equals(pth(files[k]), b1, l1), "%s: file bytes are not the encoded bytes", files[k]);
        free(b1);
        free(b2);
    }
    /* No time stamp: the same pixels a second later are the same bytes (EXR and TIFF
     * writers stamp the current time unless told not to). */
    void *b, *first[4];
    size_t l, lf[4];
    for (int k = 0; k < 4; k++)
        REQUIRE(img_encode_float(types[k], W, H, k == 2 ? 3 : 4, src, k == 0, &first[k], &lf[k], &err) == 0, "%s",
                err.msg);
    struct timespec t0, t1;
    clock_gettime(CLOCK_REALTIME, &t0);
    do {
        nanosleep(&(struct timespec){0, 50 * 1000 * 1000}, NULL);
        clock_gettime(CLOCK_REALTIME, &t1);
    } while (t1.tv_sec == t0.tv_sec);
    for (int k = 0; k < 4; k++) {
        REQUIRE(img_encode_float(types[k], W, H, k == 2 ? 3 : 4, src, k == 0, &b, &l, &err) == 0, "%s", err.msg);
        CHECK(l == lf[k] && !memcmp(b, first[k], l), "%s: bytes change with the time of day", files[k]);
        free(b);
        free(first[k]);
    }
    CHECK(img_encode_float("hdr", W, H, 4, src, 0, &b, &l, &err) == -1, "4-channel HDR accepted");
    CHECK(img_encode_float("png", W, H, 3, src, 0, &b, &l, &err) == -1, "float PNG accepted");
}

enum { EW = 37, EH = 23, ENCH = 6 }; /* not a multiple of the 16-line ZIP chunk */

typedef struct exr_fix {
    float r[EW * EH], g[EW * EH], a[EW * EH], z[EW * EH];
    uint32_t lab[EW * EH];
    exr_channel ch[ENCH];
} exr_fix;

static void exr_fix_init(exr_fix *x)
{
    sp_rng rng = sp_rng_make(42, 1);
    for (int i = 0; i < EW * EH; i++) {
        x->r[i] = (float)(sp_rng_d01(&rng) * 4.0 - 1.0);
        x->g[i] = (float)(sp_rng_d01(&rng) * 1000.0);
        x->a[i] = sp_rng_f01(&rng);
        x->z[i] = i % 7 == 0 ? INFINITY : (float)(10.0 + sp_rng_d01(&rng) * 1e3);
        x->lab[i] = i % 5 == 0 ? 0xffffffffu : sp_rng_u32(&rng) % 27u;
    }
    exr_channel ch[ENCH] = {{"R", EXR_T_HALF, x->r}, {"G", EXR_T_HALF, x->g}, {"A", EXR_T_FLOAT, x->a},
                            {"tmpl.X", EXR_T_FLOAT, x->g}, {"label", EXR_T_UINT, x->lab}, {"depth.Z", EXR_T_FLOAT, x->z}};
    memcpy(x->ch, ch, sizeof ch);
}

static void test_exr_core(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    static exr_fix x;
    exr_fix_init(&x);
    void *b1, *b2;
    size_t l1, l2;
    REQUIRE(exr_encode(EW, EH, ENCH, x.ch, &b1, &l1, &err) == 0, "%s", err.msg);
    REQUIRE(exr_encode(EW, EH, ENCH, x.ch, &b2, &l2, &err) == 0, "%s", err.msg);
    CHECK(l1 == l2 && !memcmp(b1, b2, l1), "exr_encode: two encodes differ");
    CHECK(l1 > 4 && !memcmp(b1, "\x76\x2f\x31\x01", 4), "exr_encode: no EXR magic");
    printf("exr_encode %dx%d x %d channels: %zu bytes\n", EW, EH, ENCH, l1);

    /* bytes written as they are, then read back through the file reader */
    REQUIRE(sp_file_write_atomic(pth("enc_core.exr"), b1, l1, &err) == 0, "%s", err.msg);
    for (int c = 0; c < ENCH; c++) {
        void *data;
        exr_type t;
        int w, h;
        REQUIRE(exr_read(pth("enc_core.exr"), x.ch[c].name, &w, &h, &t, &data, &err) == 0, "%s", err.msg);
        CHECK(w == EW && h == EH && t == x.ch[c].type, "%s: %dx%d type %d", x.ch[c].name, w, h, (int)t);
        size_t bad = 0;
        for (int i = 0; i < EW * EH; i++) {
            if (t == EXR_T_HALF)
                bad += ((float *)data)[i] != exr_half_to_float(exr_float_to_half(((const float *)x.ch[c].data)[i]));
            else
                bad += memcmp((uint8_t *)data + 4 * i, (const uint8_t *)x.ch[c].data + 4 * i, 4) != 0;
        }
        CHECK(bad == 0, "%s: %zu pixels differ", x.ch[c].name, bad);
        free(data);
    }
    REQUIRE(exr_write(pth("enc_core2.exr"), EW, EH, ENCH, x.ch, &err) == 0, "%s", err.msg);
    CHECK(file_equals(pth("enc_core2.exr"), b1, l1), "exr_write: file bytes are not the encoded bytes");
    free(b2);

    /* bad arguments are errors, not asserts */
    void *b = NULL;
    size_t l = 0;
    exr_channel many[65];
    for (int i = 0; i < 65; i++) many[i] = (exr_channel){"R", EXR_T_FLOAT, x.a};
    CHECK(exr_encode(EW, EH, 0, x.ch, &b, &l, &err) == -1 && strstr(err.msg, "1..64"), "0 channels: %s", err.msg);
    CHECK(exr_encode(EW, EH, 65, many, &b, &l, &err) == -1 && strstr(err.msg, "1..64"), "65 channels: %s", err.msg);
    CHECK(exr_encode(EW, EH, 2, many, &b, &l, &err) == -1 && strstr(err.msg, "twice"), "%s", err.msg);
    CHECK(exr_encode(EW, EH, 1, NULL, &b, &l, &err) == -1, "NULL channels accepted");
    exr_channel noname = {"", EXR_T_FLOAT, x.a}, nodata = {"R", EXR_T_FLOAT, NULL}, badtype = {"R", (exr_type)7, x.a};
    CHECK(exr_encode(EW, EH, 1, &noname, &b, &l, &err) == -1, "empty name accepted");
    CHECK(exr_encode(EW, EH, 1, &nodata, &b, &l, &err) == -1, "no data accepted");
    CHECK(exr_encode(EW, EH, 1, &badtype, &b, &l, &err) == -1, "bad type accepted");
    CHECK(exr_write(pth("bad.exr"), -1, EH, 1, x.ch, &err) == -1 && strstr(err.msg, pth("bad.exr")),
          "error does not name the file: %s", err.msg);
    CHECK(!b && !sp_path_exists(pth("bad.exr")), "failed encode left something");

    /* Truncations at ~150 lengths and single-byte corruptions everywhere: exr_read gives
     * data or an error naming the file, and never crashes (ASan) or hangs (ctest timeout). */
    const char *p = pth("corrupt.exr");
    uint8_t *buf = malloc(l1);
    REQUIRE(buf, "oom");
    int errors = 0, reads = 0, unnamed = 0;
    sp_rng rng = sp_rng_make(77, 5);
    for (size_t cut = 0; cut < l1; cut += 1 + cut / 32) {
        REQUIRE(sp_file_write_atomic(p, b1, cut, &err) == 0, "%s", err.msg);
        for (int c = 0; c < ENCH; c++) {
            void *data = NULL;
            int w, h, rc = exr_read(p, x.ch[c].name, &w, &h, NULL, &data, &err);
            reads++;
            if (rc == 0) free(data);
            else {
                errors++;
                unnamed += !strstr(err.msg, p);
            }
        }
    }
    CHECK(errors == reads, "%d of %d reads of a truncated file succeeded", reads - errors, reads);
    int flips = 0;
    for (size_t pos = 0; pos < l1; pos += 1 + pos / 64) {
        memcpy(buf, b1, l1);
        buf[pos] = (uint8_t)(buf[pos] ^ (1u + sp_rng_u32(&rng) % 255u));
        REQUIRE(sp_file_write_atomic(p, buf, l1, &err) == 0, "%s", err.msg);
        flips++;
        for (int c = 0; c < ENCH; c++) {
            void *data = NULL;
            int w, h, rc = exr_read(p, x.ch[c].name, &w, &h, NULL, &data, &err);
            if (rc == 0) free(data);
            else unnamed += !strstr(err.msg, p);
        }
        int w, h, n;
        char **names;
        if (exr_list(p, &w, &h, &n, &names, NULL, &err) == 0) exr_free_names(names, n);
        else unnamed += !strstr(err.msg, p);
    }
    printf("exr_read: %d truncated reads all errors; %d corrupted files read without a crash\n", reads, flips);
    CHECK(unnamed == 0, "%d errors do not name the file", unnamed);
    free(buf);
    free(b1);
}

int main(void)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    REQUIRE(sp_mkdirs(dir, &err) == 0, "%s", err.msg);
    test_exr_core();
    test_u8();
    test_float();
    test_png_speed();
    return sp_test_result();
}
