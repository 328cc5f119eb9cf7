/* A sample's parameters as JSON (the annotation's "params"): a 1-sample dataset run, then
 * `sphear-gen render --params` of its annotation gives the dataset's image byte for byte; the
 * params read back and written again are the same text (JSON -> sample -> JSON), and equal what
 * the dataset wrote; a damaged, incomplete or out-of-range params file is refused with an
 * error naming the member and exit code 3. */
#include <cJSON.h>

#include "gen_util.h"
#include "jw.h"
#include "recipe.h"
#include "sample.h"
#include "sp_paths.h"

static const char *bin, *model;
static char root[4096];

static const char recipe_text[] =
    "[dataset]\nname = \"params\"\ncount = 1\nseed = 11\n"
    "[image]\nwidth = 80\nheight = 80\nspp = 4\nmax_depth = 3\n"
    "[camera]\nyaw_deg = { uniform = [-20, 20] }\npitch_deg = { uniform = [-10, 10] }\n"
    "principal_jitter_px = 2\n"
    "[head]\nexpression = \"jaw_open\"\nyaw_deg = { uniform = [-15, 15] }\n"
    "[hair]\nstyle = \"short\"\nfrizz = { uniform = [0, 0.5] }\n"
    "[teeth]\nmissing_prob = 0.5\n"
    "[lighting]\nkey_light = true\nhdri = \"studio\"\n"
    "[background]\nmode = \"hdri_blur\"\n";

static char *params_text(const char *annotation_text)
{
    cJSON *j = cJSON_Parse(annotation_text);
    char *t = j ? cJSON_PrintUnformatted(cJSON_GetObjectItemCaseSensitive(j, "params")) : NULL;
    cJSON_Delete(j);
    return t;
}

/* Writes text to root/name and runs render --params on it: the exit code; stderr in root/err.txt. */
static int render_file(const char *name, const char *text, size_t len, char *errbuf, size_t errsize)
{
    char p[4200], out[4200], ep[4200];
    sp_err e;
    sp_pathf(p, sizeof p, "%s/%s", root, name);
    sp_pathf(out, sizeof out, "%s/%s.png", root, name);
    sp_pathf(ep, sizeof ep, "%s/err.txt", root);
    if (sp_file_write_atomic(p, text, len, &e)) return -1;
    int rc = gu_run(ep, "%s render --params %s -o %s --model %s", bin, p, out, model);
    size_t el = 0;
    char *t = gu_read(ep, &el);
    snprintf(errbuf, errsize, "%s", t ? t : "");
    free(t);
    return rc;
}

/* The annotation with one edit: member `sec.key` of params set to raw JSON `value` (NULL:
 * removed; key NULL: the whole section removed). */
static char *edited(const char *ann, const char *sec, const char *key, const char *value)
{
    cJSON *j = cJSON_Parse(ann);
    cJSON *p = cJSON_GetObjectItemCaseSensitive(j, "params");
    if (!key) {
        cJSON_DeleteItemFromObjectCaseSensitive(p, sec);
    } else {
        cJSON *s = cJSON_GetObjectItemCaseSensitive(p, sec);
        if (value) {
            cJSON *v = cJSON_Parse(value);
            if (cJSON_GetObjectItemCaseSensitive(s, key)) cJSON_ReplaceItemInObjectCaseSensitive(s, key, v);
            else cJSON_AddItemToObject(s, key, v);
        } else {
            cJSON_DeleteItemFromObjectCaseSensitive(s, key);
        }
    }
    char *t = cJSON_PrintUnformatted(j);
    cJSON_Delete(j);
    return t;
}

static void refused(const char *what, const char *text, const char *want)
{
    char msg[4096];
    int rc = render_file("bad.json", text, strlen(text), msg, sizeof msg);
    CHECK(rc == 3 && strstr(msg, want), "%s: exit %d (want 3), message '%s' should name '%s'", what, rc,
          msg, want);
    printf("%-34s exit %d: %s", what, rc, msg);
}

int main(void)
{
    bin = sp_test_env("SPHEAR_BIN", "./sphear-gen");
    model = sp_test_env("SPHEAR_MODEL", "assets/sphear-head.safetensors");
    if (!sp_path_exists(SP_BLENDER_HDRI_DIR "/studio.exr")) {
        printf("SKIP: %s/studio.exr missing (blender-data)\n", SP_BLENDER_HDRI_DIR);
        return 77;
    }
    snprintf(root, sizeof root, "%s/test_gen_params", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s", root, root) == 0, "mkdir");
    char rp[4200], ann_path[4200], img[4200], out[4200];
    sp_pathf(rp, sizeof rp, "%s/params.toml", root);
    sp_err err;
    REQUIRE(sp_file_write_atomic(rp, recipe_text, sizeof recipe_text - 1, &err) == 0, "%s", err.msg);
    REQUIRE(gu_run(NULL, "%s %s -o %s/ds --model %s", bin, rp, root, model) == 0, "dataset run failed");
    sp_pathf(ann_path, sizeof ann_path, "%s/ds/annotations/000000.json", root);
    sp_pathf(img, sizeof img, "%s/ds/images/000000.png", root);
    size_t alen = 0;
    char *ann = gu_read(ann_path, &alen);
    REQUIRE(ann, "no annotation");

    /* 1. re-render from the annotation alone */
    sp_pathf(out, sizeof out, "%s/again.png", root);
    int rc = gu_run(NULL, "%s render --params %s -o %s --model %s --threads 1", bin, ann_path, out, model);
    CHECK(rc == 0, "render --params: exit %d", rc);
    CHECK(gu_same_file(img, out), "render --params of the annotation equals the dataset's image");
    /* the params object on its own works the same */
    char *pt = params_text(ann);
    REQUIRE(pt, "annotation without params");
    char msg[4096];
    CHECK(render_file("params-only.json", pt, strlen(pt), msg, sizeof msg) == 0, "params alone: %s", msg);
    sp_pathf(out, sizeof out, "%s/params-only.json.png", root);
    CHECK(gu_same_file(img, out), "render --params of the params object alone equals the dataset's image");

    /* 2. round trip: the recipe's sample -> JSON equals the annotation's params; JSON -> sample
     * -> JSON is the same text */
    rcp_recipe *r;
    REQUIRE(rcp_load(rp, NULL, 0, &r, &err) == 0, "%s", err.msg);
    smp_sample s, t;
    REQUIRE(smp_init(&s, r, &err) == 0 && smp_init(&t, NULL, &err) == 0, "init");
    REQUIRE(smp_draw(&s, 11, 0, &err) == 0, "%s", err.msg);
    jw w1, w2;
    jw_init(&w1);
    jw_init(&w2);
    smp_write_json(&s, &w1);
    REQUIRE(jw_ok(&w1), "jw");
    char *p1;
    {
        char *wrap = malloc(w1.len + 16);
        REQUIRE(wrap, "oom");
        snprintf(wrap, w1.len + 16, "{\"params\":%s}", w1.buf);
        p1 = params_text(wrap);
        free(wrap);
    }
    CHECK(p1 && !strcmp(p1, pt), "the dataset's params are smp_write_json of smp_draw's sample");
    free(p1);
    CHECK(smp_from_json(&t, w1.buf, w1.len, &err) == 0, "from_json: %s", err.msg);
    smp_write_json(&t, &w2);
    CHECK(w1.len == w2.len && !memcmp(w1.buf, w2.buf, w1.len), "JSON -> sample -> JSON is identical");
    CHECK(!memcmp(&s.hair.p, &t.hair.p, sizeof s.hair.p) && !memcmp(&s.head, &t.head, sizeof s.head) &&
              !memcmp(&s.camera, &t.camera, sizeof s.camera) &&
              !memcmp(s.lighting.key_dir, t.lighting.key_dir, sizeof s.lighting.key_dir),
          "the sample read back has the same bits (hair, head, camera, key light)");
    CHECK(s.lighting.key_light && (s.lighting.key_dir[0] != 0 || s.lighting.key_dir[1] != 0),
          "the key light's direction is recorded");
    {
        cJSON *j = cJSON_Parse(ann);
        const cJSON *p = cJSON_GetObjectItemCaseSensitive(j, "params");
        const cJSON *ap = cJSON_GetObjectItemCaseSensitive(p, "appearance");
        const cJSON *hair = cJSON_GetObjectItemCaseSensitive(p, "hair");
        const cJSON *li = cJSON_GetObjectItemCaseSensitive(p, "lighting");
        CHECK(cJSON_IsNumber(cJSON_GetObjectItemCaseSensitive(ap, "melanin")) &&
                  cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(hair, "code")) == HR_CODE_DIM &&
                  cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(li, "key_dir")) == 3,
              "params record the derived appearance, the hair code and the key-light direction");
        cJSON_Delete(j);
    }
    jw_free(&w1);
    jw_free(&w2);
    smp_free(&s);
    smp_free(&t);
    rcp_free(r);

    /* 3. damaged params: exit 3 with the member named */
    char *half = strndup(ann, alen / 2);
    refused("truncated file", half, "not valid JSON");
    free(half);
    char *e;
    refused("section missing", e = edited(ann, "camera", NULL, NULL), "params.camera");
    free(e);
    refused("field missing", e = edited(ann, "hair", "frizz", NULL), "params.hair.frizz");
    free(e);
    refused("wrong type", e = edited(ann, "camera", "fov_deg", "\"wide\""), "params.camera.fov_deg");
    free(e);
    refused("image size out of range", e = edited(ann, "image", "width", "100000"), "image.width");
    free(e);
    refused("appearance out of range", e = edited(ann, "appearance", "melanin", "5"), "melanin");
    free(e);
    refused("unknown member", e = edited(ann, "lighting", "exposure", "1"), "params.lighting.exposure");
    free(e);
    refused("bad tooth number", e = edited(ann, "appearance", "missing_teeth", "[40]"), "missing_teeth");
    free(e);
    free(pt);
    free(ann);
    return sp_test_result();
}
