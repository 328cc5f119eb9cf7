/* lighting.hdri as a folder/glob and the background modes, end to end with the real binary:
 *  (a) 500 generated 64x32 EXR maps in one run: every annotation names a file of the folder,
 *      and the child's max RSS stays under MAX_RSS_MB (the sc_env cache is byte-bounded and the
 *      up-front check decodes one file at a time);
 *  (b) a truncated map in the folder: exit 3 naming the file, no sample written;
 *  (c) a glob matching nothing: exit 3 naming the key, the recipe file and the pattern;
 *  (d) each background mode renders; background pixels (label 0) show the expected content
 *      (the colour, the photo's colour, a varying texture, a smooth blur) while the label plane
 *      and the landmarks are identical between modes. */
#define _XOPEN_SOURCE 700
#include <math.h>
#include <sys/resource.h>

#include "exr.h"
#include "gen_util.h"
#include "img.h"
#include "sp_labels.h"

#define N_MAPS 500
/* the model, the head and a 32x32 frame (240 MB measured); 500 maps would add 0.15 MB each.
 * ASan's shadow memory and quarantine add about 200 MB. */
#if defined(__SANITIZE_ADDRESS__)
#define MAX_RSS_MB 800
#else
#define MAX_RSS_MB 400
#endif

static const char base_recipe[] =
    "[dataset]\nname = \"hs\"\ncount = 3\nseed = 5\n"
    "[image]\nwidth = 32\nheight = 32\nspp = 1\nmax_depth = 1\n"
    "[outputs]\nmasks = true\n"
    "[hair]\nstyle = \"bald\"\n";

static char root[4096];

static int write_recipe(const char *name, const char *extra, char *path, size_t n)
{
    char text[8192];
    snprintf(text, sizeof text, "%s%s", base_recipe, extra);
    sp_pathf(path, n, "%s/%s", root, name);
    sp_err err;
    return sp_file_write_atomic(path, text, strlen(text), &err);
}

static char *read_text(const char *path)
{
    size_t n;
    char *t = gu_read(path, &n);
    if (!t) return NULL;
    char *z = realloc(t, n + 1);
    if (!z) { free(t); return NULL; }
    z[n] = 0;
    return z;
}

/* The mean RGB of the label-0 pixels with label-0 neighbours of a PNG; also the spread (largest max - min of a channel). */
static int bg_stats(const char *png, const uint32_t *label, int w, int h, double mean[3], double *spread)
{
    int iw, ih, c;
    float *d;
    sp_err err;
    if (img_read_float(png, &iw, &ih, &c, &d, &err) || iw != w || ih != h) return -1;
    double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    int n = 0;
    mean[0] = mean[1] = mean[2] = 0;
    for (int i = 0; i < w * h; i++) {
        int x = i % w, y = i / w, inner = 1; /* away from the head's antialiased outline */
        for (int dy = -1; dy <= 1; dy++)
            for (int dx = -1; dx <= 1; dx++) {
                int xx = x + dx, yy = y + dy;
                if (xx >= 0 && yy >= 0 && xx < w && yy < h && label[yy * w + xx] != SP_LABEL_BACKGROUND) inner = 0;
            }
        if (!inner) continue;
        for (int k = 0; k < 3; k++) {
            double v = d[(size_t)i * (size_t)c + (size_t)k];
            mean[k] += v;
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
        n++;
    }
    for (int k = 0; k < 3; k++) mean[k] /= n ? n : 1;
    *spread = 0;
    for (int k = 0; k < 3; k++) *spread = hi[k] - lo[k] > *spread ? hi[k] - lo[k] : *spread;
    free(d);
    return n;
}

int main(void)
{
    const char *bin = sp_test_need_env("SPHEAR_BIN");
    sp_pathf(root, sizeof root, "%s/test_gen_hdri_sets", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s/maps %s/bad %s/photos", root, root, root, root) == 0, "mkdir");
    sp_err err;

    /* 500 small maps, each a distinct sky colour */
    float map[64 * 32 * 3];
    for (int m = 0; m < N_MAPS; m++) {
        for (int i = 0; i < 64 * 32; i++) {
            map[3 * i] = 0.2f + (float)(m % 10) * 0.1f;
            map[3 * i + 1] = 0.5f + (float)(i / 64) / 64.0f;
            map[3 * i + 2] = 0.3f + (float)(m / 10) * 0.01f;
        }
        char p[4300];
        sp_pathf(p, sizeof p, "%s/maps/m%03d.exr", root, m);
        REQUIRE(img_write_float(p, 64, 32, 3, map, 1, &err) == 0, "%s", err.msg);
    }

    /* (a) */
    char rp[4300], out[4400], ep[4400];
    REQUIRE(write_recipe("a.toml", "[lighting]\nhdri = \"maps/*.exr\"\ncache_mb = 1\n", rp, sizeof rp) == 0, "recipe");
    sp_pathf(out, sizeof out, "%s/out_a", root);
    sp_pathf(ep, sizeof ep, "%s/a.err", root);
    int rc = gu_run(ep, "%s %s -o %s --threads 1", bin, rp, out);
    struct rusage ru;
    getrusage(RUSAGE_CHILDREN, &ru);
    CHECK(rc == 0, "run over 500 maps: exit %d", rc);
    printf("500 maps: child max RSS %.1f MB (bound %d MB)\n", (double)ru.ru_maxrss / 1024.0, MAX_RSS_MB);
    CHECK(ru.ru_maxrss / 1024 < MAX_RSS_MB, "max RSS %ld kB", ru.ru_maxrss);
    for (int i = 0; i < 3; i++) {
        char ap[4500];
        sp_pathf(ap, sizeof ap, "%s/annotations/%06d.json", out, i);
        char *t = read_text(ap);
        CHECK(t && strstr(t, "\"hdri_path\":\"") && strstr(t, "/maps/m"), "annotation %d names a map of the folder", i);
        char *hp = t ? strstr(t, "\"hdri_path\"") : NULL;
        if (hp) printf("sample %d: %.80s\n", i, hp);
        free(t);
    }

    /* (b) a truncated map among good ones */
    REQUIRE(gu_run(NULL, "cp %s/maps/m00[0-4].exr %s/bad/ && head -c 300 %s/maps/m005.exr > %s/bad/m003b.exr",
                   root, root, root, root) == 0, "bad folder");
    REQUIRE(write_recipe("b.toml", "[lighting]\nhdri = \"bad/\"\n", rp, sizeof rp) == 0, "recipe");
    sp_pathf(out, sizeof out, "%s/out_b", root);
    sp_pathf(ep, sizeof ep, "%s/b.err", root);
    rc = gu_run(ep, "%s %s -o %s --threads 1", bin, rp, out);
    char *et = read_text(ep);
    printf("truncated: exit %d: %s", rc, et ? et : "");
    CHECK(rc == 3 && et && strstr(et, "m003b.exr"), "truncated map: exit 3 naming it");
    free(et);
    char probe[4500];
    sp_pathf(probe, sizeof probe, "%s/images/000000.png", out);
    CHECK(!sp_path_exists(probe), "no sample written");
    sp_pathf(probe, sizeof probe, "%s/annotations/000000.json", out);
    CHECK(!sp_path_exists(probe), "no annotation written");

    /* (c) a glob matching nothing, at check and at run */
    REQUIRE(write_recipe("c.toml", "[lighting]\nhdri = \"maps/*.hdr\"\n", rp, sizeof rp) == 0, "recipe");
    sp_pathf(ep, sizeof ep, "%s/c.err", root);
    for (int k = 0; k < 2; k++) {
        rc = gu_run(ep, k ? "%s %s -o %s/out_c" : "%s check %s", bin, rp, root);
        et = read_text(ep);
        printf("no match (%s): exit %d: %s", k ? "run" : "check", rc, et ? et : "");
        CHECK(rc == 3 && et && strstr(et, "c.toml") && strstr(et, "lighting.hdri") && strstr(et, "maps/*.hdr"),
              "a glob matching nothing names the recipe, the key and the pattern");
        free(et);
    }

    /* (d) background modes: one photo (a uniform colour, so any crop shows it) */
    {
        uint8_t px[40 * 30 * 3];
        for (int i = 0; i < 40 * 30; i++) { px[3 * i] = 200; px[3 * i + 1] = 40; px[3 * i + 2] = 90; }
        char pp[4400];
        sp_pathf(pp, sizeof pp, "%s/photos/red.png", root);
        REQUIRE(img_write_u8(pp, 40, 30, 3, px, 90, &err) == 0, "%s", err.msg);
    }
    static const char *const modes[] = {"hdri", "hdri_blur", "color", "image", "texture"};
    uint32_t *label0 = NULL;
    char *lm0 = NULL;
    int w = 0, h = 0;
    for (int m = 0; m < 5; m++) {
        char extra[1024], name[64];
        snprintf(extra, sizeof extra,
                 "[lighting]\nhdri = \"maps/m007.exr\"\n[background]\nmode = \"%s\"\ncolor = [0.2, 0.6, 0.1]\n"
                 "images = [\"photos/\"]\ntexture = \"checks\"\ntexture_scale = 4\n"
                 "color_min = [0.0, 0.0, 0.0]\ncolor_max = [1.0, 1.0, 1.0]\n",
                 modes[m]);
        snprintf(name, sizeof name, "d_%s.toml", modes[m]);
        REQUIRE(write_recipe(name, extra, rp, sizeof rp) == 0, "recipe");
        sp_pathf(out, sizeof out, "%s/out_d_%s", root, modes[m]);
        rc = gu_run(NULL, "%s %s -o %s -n 1 --threads 1", bin, rp, out);
        CHECK(rc == 0, "mode %s: exit %d", modes[m], rc);
        if (rc) continue;
        char mp[4500], ip[4500], ap[4500];
        sp_pathf(mp, sizeof mp, "%s/masks/000000.exr", out);
        sp_pathf(ip, sizeof ip, "%s/images/000000.png", out);
        sp_pathf(ap, sizeof ap, "%s/annotations/000000.json", out);
        exr_type ty;
        void *lab;
        REQUIRE(exr_read(mp, "label", &w, &h, &ty, &lab, &err) == 0, "%s", err.msg);
        double mean[3] = {0, 0, 0}, spread = 0;
        int nbg = bg_stats(ip, lab, w, h, mean, &spread);
        printf("mode %-9s: %d background pixels, mean (%.3f %.3f %.3f), spread %.3f\n", modes[m], nbg, mean[0],
               mean[1], mean[2], spread);
        CHECK(nbg > 50, "mode %s: background pixels exist", modes[m]);
        char *t = read_text(ap);
        /* landmarks: the annotation's "landmarks" member onward up to "params" */
        char *lm = t ? strstr(t, "\"landmarks") : NULL;
        lm = lm ? strdup(lm) : NULL;
        char *pe = lm ? strstr(lm, "\"params\"") : NULL;
        if (pe) *pe = 0;
        if (!m) {
            label0 = lab;
            lm0 = lm;
        } else {
            CHECK(!memcmp(label0, lab, sizeof(uint32_t) * (size_t)w * (size_t)h), "mode %s: label plane unchanged", modes[m]);
            CHECK(lm && lm0 && !strcmp(lm, lm0), "mode %s: landmarks unchanged", modes[m]);
            free(lab);
            free(lm);
        }
        /* the displayed colour of a linear value v is about v^(1/2.2) */
        if (!strcmp(modes[m], "color"))
            CHECK(fabs(mean[0] - pow(0.2, 1 / 2.2)) < 0.06 && fabs(mean[1] - pow(0.6, 1 / 2.2)) < 0.06 &&
                      fabs(mean[2] - pow(0.1, 1 / 2.2)) < 0.06 && spread < 0.02,
                  "mode color: the background is the colour");
        if (!strcmp(modes[m], "image"))
            CHECK(fabs(mean[0] - 200 / 255.0) < 0.06 && fabs(mean[1] - 40 / 255.0) < 0.06 &&
                      fabs(mean[2] - 90 / 255.0) < 0.06 && t && strstr(t, "red.png") && strstr(t, "\"crop_pos\""),
                  "mode image: the background is the photo (recorded with its crop)");
        if (!strcmp(modes[m], "texture"))
            CHECK(spread > 0.1 && t && strstr(t, "\"texture\":\"checks\""), "mode texture: the backdrop varies");
        if (!strcmp(modes[m], "hdri_blur")) CHECK(spread < 0.25, "mode hdri_blur: smooth");
        free(t);
    }
    free(label0);
    free(lm0);
    if (!sp_test_failures) gu_run(NULL, "rm -rf %s", root);
    return sp_test_result();
}
