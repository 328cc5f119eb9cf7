/* outputs.rgb and outputs.landmarks do what the schema says: rgb = false writes no image (the
 * record lists none, a second run finds the sample done, "image" is null, and the labels are
 * those of the full render); landmarks = false writes no landmark arrays; COCO keypoints need
 * both (a recipe asking for COCO without them is refused, exit 3). */
#include <cJSON.h>

#include "gen_util.h"
#include "sp_paths.h"

static const char *bin, *model;
static char root[4096];

static const char recipe_text[] =
    "[dataset]\nname = \"outs\"\ncount = 1\nseed = 5\n"
    "[image]\nwidth = 64\nheight = 64\nspp = 4\nmax_depth = 3\n"
    "[outputs]\nlabel_png = true\n"
    "[hair]\nstyle = \"short\"\n[lighting]\nhdri = \"studio\"\n";

static int run(const char *dir, const char *sets, const char *err_path)
{
    return gu_run(err_path, "%s %s/outs.toml -o %s/%s --model %s %s", bin, root, root, dir, model, sets);
}

static cJSON *read_json(const char *dir, const char *rel)
{
    char p[4200];
    sp_pathf(p, sizeof p, "%s/%s/%s", root, dir, rel);
    char *t = gu_read(p, NULL);
    cJSON *j = t ? cJSON_Parse(t) : NULL;
    free(t);
    return j;
}

int main(void)
{
    bin = sp_test_env("SPHEAR_BIN", "./sphear-gen");
    model = sp_test_env("SPHEAR_MODEL", "assets/sphear-head.safetensors");
    if (!sp_path_exists(SP_BLENDER_HDRI_DIR "/studio.exr")) {
        printf("SKIP: %s/studio.exr missing (blender-data)\n", SP_BLENDER_HDRI_DIR);
        return 77;
    }
    snprintf(root, sizeof root, "%s/test_gen_params_outputs", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s", root, root) == 0, "mkdir");
    char rp[4200], p[4200], q[4200], ep[4200];
    sp_pathf(rp, sizeof rp, "%s/outs.toml", root);
    sp_pathf(ep, sizeof ep, "%s/err.txt", root);
    sp_err err;
    REQUIRE(sp_file_write_atomic(rp, recipe_text, sizeof recipe_text - 1, &err) == 0, "%s", err.msg);

    REQUIRE(run("full", "", NULL) == 0, "full run");
    /* rgb = false */
    CHECK(run("norgb", "--set outputs.rgb=false", NULL) == 0, "rgb = false run");
    sp_pathf(p, sizeof p, "%s/norgb/images/000000.png", root);
    CHECK(!sp_path_exists(p), "outputs.rgb = false writes no image");
    sp_pathf(p, sizeof p, "%s/norgb/labels/000000.png", root);
    sp_pathf(q, sizeof q, "%s/full/labels/000000.png", root);
    CHECK(gu_same_file(p, q), "the labels without the colour pass equal the full render's");
    cJSON *a = read_json("norgb", "annotations/000000.json"), *b = read_json("full", "annotations/000000.json");
    CHECK(a && cJSON_IsNull(cJSON_GetObjectItemCaseSensitive(a, "image")), "annotation's image is null");
    CHECK(a && b && cJSON_Compare(cJSON_GetObjectItemCaseSensitive(a, "landmarks_2d"),
                                  cJSON_GetObjectItemCaseSensitive(b, "landmarks_2d"), 1) &&
              cJSON_Compare(cJSON_GetObjectItemCaseSensitive(a, "face_mask"),
                            cJSON_GetObjectItemCaseSensitive(b, "face_mask"), 1),
          "landmarks and face mask do not depend on the colour pass");
    cJSON_Delete(a);
    cJSON *rec = read_json("norgb", "records/000000.json");
    const cJSON *files = cJSON_GetObjectItemCaseSensitive(rec, "files"), *it;
    int nimg = 0, nfiles = 0;
    cJSON_ArrayForEach(it, files) {
        nfiles++;
        nimg += cJSON_IsString(it) && !strncmp(it->valuestring, "images/", 7);
    }
    CHECK(rec && nfiles == 2 && nimg == 0, "the record lists the label PNG and the annotation only (%d files)", nfiles);
    cJSON_Delete(rec);
    CHECK(run("norgb", "--set outputs.rgb=false", ep) == 0, "rgb = false run again");
    char *msg = gu_read(ep, NULL);
    CHECK(msg && strstr(msg, "0 new, 1 already done"), "the second run finds the sample done: %s", msg ? msg : "");
    free(msg);

    /* landmarks = false */
    CHECK(run("nolm", "--set outputs.landmarks=false", NULL) == 0, "landmarks = false run");
    a = read_json("nolm", "annotations/000000.json");
    static const char *const gone[] = {"landmarks_2d", "landmarks_3d", "visibility", "face_box"};
    for (int k = 0; k < 4; k++)
        CHECK(a && !cJSON_GetObjectItemCaseSensitive(a, gone[k]), "landmarks = false: no %s", gone[k]);
    CHECK(a && cJSON_GetObjectItemCaseSensitive(a, "head_pose") && cJSON_GetObjectItemCaseSensitive(a, "params"),
          "the rest of the annotation is there");
    sp_pathf(p, sizeof p, "%s/nolm/images/000000.png", root);
    sp_pathf(q, sizeof q, "%s/full/images/000000.png", root);
    CHECK(gu_same_file(p, q), "landmarks = false leaves the image as it was");
    cJSON_Delete(a);
    cJSON_Delete(b);

    /* COCO needs both */
    int rc = run("coco", "--set outputs.coco=true --set outputs.landmarks=false", ep);
    msg = gu_read(ep, NULL);
    CHECK(rc == 3 && msg && strstr(msg, "outputs.coco"), "coco without landmarks: exit %d, %s", rc, msg ? msg : "");
    free(msg);
    return sp_test_result();
}
