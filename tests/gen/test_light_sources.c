/* lighting.source = "sky" and "studio" in real dataset runs (tiny images): the same recipe,
 * seed and index as under "hdri" give identical landmarks, visibility, face box, face mask and
 * label plane (the lights are not geometry, the backdrop is background), different pixels;
 * a studio run is byte-identical with 1 and 2 threads; `render --params` of a sky and a studio
 * annotation reproduces the dataset's image byte for byte (the new params round-trip); the
 * new keys appear in the params with the drawn values. */
#include <cJSON.h>

#include "exr.h"
#include "gen_util.h"

static const char *bin, *model;
static char root[4096];

static void run(const char *src, const char *tag, int threads)
{
    char rp[4200];
    sp_pathf(rp, sizeof rp, "%s/%s.toml", root, tag);
    char text[1024];
    snprintf(text, sizeof text,
             "[dataset]\nname = \"ls\"\ncount = 2\nseed = 5\n"
             "[image]\nwidth = 48\nheight = 48\nspp = 2\nmax_depth = 2\n"
             "[outputs]\nmasks = true\n"
             "[lighting]\nsource = \"%s\"\nhdri = \"studio\"\nsky_sun_azimuth_deg = 180\n"
             "area_count = 3.5\narea_shape = { choice = [\"rect\", \"sphere\"] }\n",
             src);
    sp_err err;
    REQUIRE(sp_file_write_atomic(rp, text, strlen(text), &err) == 0, "%s", err.msg);
    REQUIRE(gu_run(NULL, "%s %s -o %s/%s --model %s --threads %d > /dev/null", bin, rp, root, tag, model, threads) == 0,
            "run %s failed", tag);
}

static cJSON *annotation(const char *tag, int i)
{
    char p[4300];
    sp_pathf(p, sizeof p, "%s/%s/annotations/%06d.json", root, tag, i);
    size_t n;
    char *t = gu_read(p, &n);
    REQUIRE(t, "read %s", p);
    cJSON *j = cJSON_Parse(t);
    free(t);
    REQUIRE(j, "parse %s", p);
    return j;
}

static int same_member(const cJSON *a, const cJSON *b, const char *k)
{
    char *x = cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(a, k));
    char *y = cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(b, k));
    int same = x && y && !strcmp(x, y);
    free(x);
    free(y);
    return same;
}

static void *label_plane(const char *tag, int i, int *w, int *h)
{
    char p[4300];
    sp_pathf(p, sizeof p, "%s/%s/masks/%06d.exr", root, tag, i);
    exr_type ty;
    void *d;
    sp_err err;
    REQUIRE(exr_read(p, "label", w, h, &ty, &d, &err) == 0, "%s", err.msg);
    return d;
}

int main(void)
{
    bin = sp_test_need_env("SPHEAR_BIN");
    model = sp_test_need_env("SPHEAR_MODEL");
    sp_pathf(root, sizeof root, "%s/test_gen_light_sources", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s", root, root) == 0, "mkdir");
    run("hdri", "hdri", 2);
    run("sky", "sky", 2);
    run("studio", "studio", 2);
    run("studio", "studio1", 1);
    const char *tags[2] = {"sky", "studio"};
    for (int i = 0; i < 2; i++) {
        cJSON *h = annotation("hdri", i);
        for (int t = 0; t < 2; t++) {
            cJSON *o = annotation(tags[t], i);
            const char *keys[] = {"camera", "landmarks_2d", "landmarks_3d", "visibility", "face_box", "face_mask"};
            for (int k = 0; k < 6; k++) CHECK(same_member(h, o, keys[k]), "%s %d: %s differs from hdri", tags[t], i, keys[k]);
            const cJSON *pr = cJSON_GetObjectItemCaseSensitive(o, "params");
            const cJSON *src = cJSON_GetObjectItemCaseSensitive(pr, "lighting.source");
            CHECK(cJSON_IsString(src) && !strcmp(src->valuestring, tags[t]), "%s: lighting.source in params", tags[t]);
            CHECK(cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(pr, "lighting.area_kelvin")) &&
                      cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(pr, "lighting.sky_turbidity")),
                  "%s: drawn keys in params", tags[t]);
            cJSON_Delete(o);
            int w, hh, w2, h2;
            uint32_t *a = label_plane("hdri", i, &w, &hh), *b = label_plane(tags[t], i, &w2, &h2);
            int diff = 0, face = 0;
            for (int p = 0; p < w * hh; p++) { diff += a[p] != b[p]; face += a[p] != 0; }
            CHECK(w == w2 && hh == h2 && diff == 0 && face > 100, "%s %d: %d label pixels differ (%d face)", tags[t], i,
                  diff, face);
            free(a);
            free(b);
            char pa[4300], pb[4300];
            sp_pathf(pa, sizeof pa, "%s/hdri/images/%06d.png", root, i);
            sp_pathf(pb, sizeof pb, "%s/%s/images/%06d.png", root, tags[t], i);
            CHECK(!gu_same_file(pa, pb), "%s %d: the same image as under the HDRI", tags[t], i);
        }
        cJSON_Delete(h);
    }
    /* threads */
    char a[4300], b[4300];
    for (int i = 0; i < 2; i++) {
        sp_pathf(a, sizeof a, "%s/studio/images/%06d.png", root, i);
        sp_pathf(b, sizeof b, "%s/studio1/images/%06d.png", root, i);
        CHECK(gu_same_file(a, b), "studio %d: 1 and 2 threads differ", i);
    }
    /* render --params reproduces the image: the new params round-trip */
    for (int t = 0; t < 2; t++) {
        cJSON *o = annotation(tags[t], 1);
        char *pt = cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(o, "params"));
        cJSON_Delete(o);
        char pp[4300], op[4300];
        sp_pathf(pp, sizeof pp, "%s/%s_params.json", root, tags[t]);
        sp_err err;
        REQUIRE(sp_file_write_atomic(pp, pt, strlen(pt), &err) == 0, "%s", err.msg);
        free(pt);
        sp_pathf(op, sizeof op, "%s/%s_rerender.png", root, tags[t]);
        CHECK(gu_run(NULL, "%s render --params %s -o %s --model %s > /dev/null", bin, pp, op, model) == 0, "render --params %s", tags[t]);
        sp_pathf(a, sizeof a, "%s/%s/images/%06d.png", root, tags[t], 1);
        CHECK(gu_same_file(a, op), "%s: render --params differs from the dataset image", tags[t]);
    }
    return sp_test_result();
}
