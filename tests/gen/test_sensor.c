/* Camera and sensor effects in a real dataset run (tiny images): with every sensor effect on
 * (exposure, noise, white balance, response, JPEG artefacts) and with the lens and shake on as
 * well, the annotations (landmarks, visibility, face box, face mask, camera; everything but
 * "params") and the label PNGs are identical to the run without effects, the masks EXR too
 * when only the sensor effects are on (with the lens, its alpha is the blurred coverage of the
 * RGB, the label and template planes stay the pinhole's); the RGB differs; the params record
 * the effects, `render --params` of such an annotation gives the dataset's image byte for byte,
 * and JSON -> sample -> JSON is the same text. */
#include <cJSON.h>

#include "gen_util.h"
#include "jw.h"
#include "recipe.h"
#include "sample.h"
#include "sp_paths.h"

static const char *bin, *model;
static char root[4096];

#define BASE                                                                                       \
    "[dataset]\nname = \"sn\"\ncount = 2\nseed = 3\n"                                              \
    "[image]\nwidth = 48\nheight = 48\nspp = 4\nmax_depth = 2\n"                                   \
    "[outputs]\nmasks = true\nlabel_png = true\n"                                                  \
    "[hair]\nstyle = \"short\"\n"                                                                  \
    "[lighting]\nhdri = \"studio\"\n"
#define SENSOR                                                                                     \
    "[sensor]\nexposure_ev = { uniform = [-0.5, 0.5] }\nnoise_shot = 0.004\nnoise_read = 0.01\n"   \
    "white_balance_kelvin = { uniform = [3500, 7000] }\nwhite_balance_tint = 0.1\n"                \
    "response = \"filmic\"\njpeg_quality = 40\n"
#define LENS                                                                                       \
    "[camera]\naperture_fstop = 1.4\nfocus_offset_m = 0.05\nmotion_blur_px = 3\n"

static const char plain[] = BASE, sensor[] = BASE SENSOR, lens[] = BASE SENSOR LENS;

static void run(const char *name, const char *text)
{
    char rp[4200];
    sp_err err;
    sp_pathf(rp, sizeof rp, "%s/%s.toml", root, name);
    REQUIRE(sp_file_write_atomic(rp, text, strlen(text), &err) == 0, "%s", err.msg);
    REQUIRE(gu_run(NULL, "%s %s -o %s/%s --model %s", bin, rp, root, name, model) == 0, "%s: run failed", name);
}

static cJSON *annotation(const char *ds, int i)
{
    char p[4200];
    sp_pathf(p, sizeof p, "%s/%s/annotations/%06d.json", root, ds, i);
    size_t len = 0;
    char *t = gu_read(p, &len);
    REQUIRE(t, "no %s", p);
    cJSON *j = cJSON_ParseWithLength(t, len);
    free(t);
    REQUIRE(j, "bad json %s", p);
    return j;
}

/* Every top-level member but params (and the run's timings) equal. */
static void same_annotation(const char *a, const char *b, int i)
{
    cJSON *ja = annotation(a, i), *jb = annotation(b, i);
    const cJSON *it;
    int n = 0;
    cJSON_ArrayForEach(it, ja) {
        if (!strcmp(it->string, "params") || strstr(it->string, "seconds") || !strcmp(it->string, "timing")) continue;
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(jb, it->string);
        char *sa = cJSON_PrintUnformatted(it), *sb = o ? cJSON_PrintUnformatted(o) : NULL;
        CHECK(sb && !strcmp(sa, sb), "%s vs %s sample %d: annotation member '%s' differs", a, b, i, it->string);
        free(sa);
        free(sb);
        n++;
    }
    CHECK(n >= 5 && cJSON_GetObjectItemCaseSensitive(ja, "landmarks_2d"), "annotation members compared: %d", n);
    cJSON_Delete(ja);
    cJSON_Delete(jb);
}

static int same(const char *a, const char *b, const char *rel)
{
    char pa[4200], pb[4200];
    sp_pathf(pa, sizeof pa, "%s/%s/%s", root, a, rel);
    sp_pathf(pb, sizeof pb, "%s/%s/%s", root, b, rel);
    return gu_same_file(pa, pb);
}

int main(void)
{
    bin = sp_test_env("SPHEAR_BIN", "./sphear-gen");
    model = sp_test_env("SPHEAR_MODEL", "assets/sphear-head.safetensors");
    if (!sp_path_exists(SP_BLENDER_HDRI_DIR "/studio.exr")) {
        printf("SKIP: %s/studio.exr missing (blender-data)\n", SP_BLENDER_HDRI_DIR);
        return 77;
    }
    snprintf(root, sizeof root, "%s/test_gen_sensor", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s", root, root) == 0, "mkdir");
    run("plain", plain);
    run("sensor", sensor);
    run("lens", lens);
    for (int i = 0; i < 2; i++) {
        char img[64], lab[64], msk[64];
        snprintf(img, sizeof img, "images/%06d.png", i);
        snprintf(lab, sizeof lab, "labels/%06d.png", i);
        snprintf(msk, sizeof msk, "masks/%06d.exr", i);
        same_annotation("plain", "sensor", i);
        same_annotation("plain", "lens", i);
        CHECK(same("plain", "sensor", lab) && same("plain", "lens", lab), "sample %d: label PNGs differ", i);
        CHECK(same("plain", "sensor", msk), "sample %d: masks EXR changed by the sensor effects", i);
        CHECK(!same("plain", "sensor", img) && !same("plain", "lens", img) && !same("sensor", "lens", img),
              "sample %d: the effects did not change the RGB", i);
    }
    /* the params record the effects; render --params reproduces the image */
    cJSON *ja = annotation("lens", 1);
    const cJSON *p = cJSON_GetObjectItemCaseSensitive(ja, "params");
    const cJSON *sn = cJSON_GetObjectItemCaseSensitive(p, "sensor");
    const cJSON *cam = cJSON_GetObjectItemCaseSensitive(p, "camera");
    const cJSON *q = cJSON_GetObjectItemCaseSensitive(sn, "jpeg_quality");
    const cJSON *k = cJSON_GetObjectItemCaseSensitive(sn, "white_balance_kelvin");
    const cJSON *rs = cJSON_GetObjectItemCaseSensitive(sn, "response");
    const cJSON *fs = cJSON_GetObjectItemCaseSensitive(cam, "aperture_fstop");
    CHECK(cJSON_IsNumber(q) && q->valuedouble == 40 && cJSON_IsNumber(k) && k->valuedouble >= 3500 &&
              k->valuedouble <= 7000 && cJSON_IsString(rs) && !strcmp(rs->valuestring, "filmic") &&
              cJSON_IsNumber(fs) && fs->valuedouble == 1.4,
          "params.sensor / params.camera do not record the effects");
    char *pt = cJSON_PrintUnformatted(p);
    char ap[4200], out[4200], img[4200];
    sp_pathf(ap, sizeof ap, "%s/lens/annotations/000001.json", root);
    sp_pathf(out, sizeof out, "%s/again.png", root);
    sp_pathf(img, sizeof img, "%s/lens/images/000001.png", root);
    int rc = gu_run(NULL, "%s render --params %s -o %s --model %s --threads 1", bin, ap, out, model);
    CHECK(rc == 0 && gu_same_file(img, out), "render --params (exit %d) does not reproduce the image", rc);
    /* JSON -> sample -> JSON */
    smp_sample t;
    sp_err err;
    REQUIRE(smp_init(&t, NULL, &err) == 0, "init");
    CHECK(smp_from_json(&t, pt, strlen(pt), &err) == 0, "from_json: %s", err.msg);
    jw w;
    jw_init(&w);
    smp_write_json(&t, &w);
    char *wrap = malloc(w.len + 16);
    REQUIRE(wrap, "oom");
    snprintf(wrap, w.len + 16, "{\"params\":%s}", w.buf);
    cJSON *jw2 = cJSON_Parse(wrap);
    char *p2 = jw2 ? cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(jw2, "params")) : NULL;
    CHECK(p2 && !strcmp(p2, pt), "JSON -> sample -> JSON differs");
    CHECK(t.sensor.jpeg_quality == 40 && t.camera.aperture_fstop == 1.4 && t.camera.motion_blur_px == 3,
          "typed fields read back");
    /* an annotation from before the effects (no sensor section, no lens members) still reads */
    cJSON *old = cJSON_Duplicate(p, 1);
    cJSON_DeleteItemFromObjectCaseSensitive(old, "sensor");
    cJSON *oc = cJSON_GetObjectItemCaseSensitive(old, "camera");
    cJSON_DeleteItemFromObjectCaseSensitive(oc, "aperture_fstop");
    char *ot = cJSON_PrintUnformatted(old);
    CHECK(smp_from_json(&t, ot, strlen(ot), &err) == 0 && t.camera.aperture_fstop == 0 &&
              t.sensor.jpeg_quality == 0 && !strcmp(t.sensor.response, "linear"),
          "old params without sensor/lens: %s", err.msg);
    cJSON *bad = cJSON_Duplicate(p, 1);
    cJSON_ReplaceItemInObjectCaseSensitive(cJSON_GetObjectItemCaseSensitive(bad, "sensor"), "response",
                                           cJSON_CreateString("sepia"));
    char *bt = cJSON_PrintUnformatted(bad);
    CHECK(smp_from_json(&t, bt, strlen(bt), &err) != 0 && strstr(err.msg, "params.sensor.response"),
          "unknown response accepted (%s)", err.msg);
    free(bt);
    free(ot);
    cJSON_Delete(bad);
    cJSON_Delete(old);
    free(p2);
    cJSON_Delete(jw2);
    free(wrap);
    jw_free(&w);
    smp_free(&t);
    free(pt);
    cJSON_Delete(ja);
    return sp_test_result();
}
