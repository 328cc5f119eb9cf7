/* The dataset-level files a training user reads with standard tools, made by the real binary
 * and checked field by field: COCO keypoints as the spec requires (ids from 1, the id-0 trap,
 * keypoint triples, v = 0 at x = y = 0, clipped boxes, RLE segmentation that decodes to the
 * face region of the label mask), for both layouts; label PNGs equal to the masks' label
 * channel; depth as the standard EXR "Z"; metadata.jsonl; splits that partition the set the
 * same way whatever the sharding; labels.json's flip permutations; the dataset card; and brow
 * strands labelled apart from brow skin. */
#include <cJSON.h>

#include "exr.h"
#include "gen_util.h"
#include "img.h"
#include "sp_labels.h"
#include "sp_paths.h"

static const char *bin, *recipe;
static char work[4096];

#define SMALL "--set image.width=96 --set image.height=96 --set image.spp=1"

static cJSON *read_json(const char *dir, const char *name)
{
    char p[8400];
    sp_pathf(p, sizeof p, "%s/%s", dir, name);
    char *t = gu_read(p, NULL);
    cJSON *j = t ? cJSON_Parse(t) : NULL;
    free(t);
    if (!j) fprintf(stderr, "cannot read JSON %s\n", p);
    return j;
}

static int num(const cJSON *o, const char *k, double *v)
{
    const cJSON *x = cJSON_GetObjectItemCaseSensitive(o, k);
    if (!cJSON_IsNumber(x)) return 0;
    *v = x->valuedouble;
    return 1;
}

/* Checks a COCO keypoints file against its dataset; returns the number of annotations. */
static int check_coco(const char *dir, int files_layout)
{
    cJSON *c = read_json(dir, "coco_keypoints.json");
    REQUIRE(c, "coco_keypoints.json in %s", dir);
    const cJSON *cats = cJSON_GetObjectItemCaseSensitive(c, "categories");
    const cJSON *imgs = cJSON_GetObjectItemCaseSensitive(c, "images");
    const cJSON *anns = cJSON_GetObjectItemCaseSensitive(c, "annotations");
    REQUIRE(cJSON_IsArray(cats) && cJSON_IsArray(imgs) && cJSON_IsArray(anns), "COCO top-level arrays");
    const cJSON *cat = cJSON_GetArrayItem(cats, 0);
    double cid;
    CHECK(num(cat, "id", &cid) && cid == 1, "category id 1");
    const cJSON *kn = cJSON_GetObjectItemCaseSensitive(cat, "keypoints");
    const cJSON *sk = cJSON_GetObjectItemCaseSensitive(cat, "skeleton");
    CHECK(cJSON_GetArraySize(kn) == 478, "478 keypoint names");
    CHECK(cJSON_GetArraySize(sk) > 100, "a skeleton from the contours (%d pairs)", cJSON_GetArraySize(sk));
    const cJSON *it;
    cJSON_ArrayForEach(it, sk) {
        int a = (int)cJSON_GetArrayItem(it, 0)->valuedouble, b = (int)cJSON_GetArrayItem(it, 1)->valuedouble;
        if (a < 1 || a > 478 || b < 1 || b > 478 || a == b) { CHECK(0, "skeleton pair %d-%d not 1-based in 1..478", a, b); break; }
    }
    int nimg = cJSON_GetArraySize(imgs), nann = 0;
    double W = 0, H = 0;
    cJSON_ArrayForEach(it, imgs) {
        double id;
        CHECK(num(it, "id", &id) && id >= 1, "image id >= 1 (pycocotools treats 0 as no match)");
        CHECK(num(it, "width", &W) && num(it, "height", &H), "image size");
        const cJSON *fn = cJSON_GetObjectItemCaseSensitive(it, "file_name");
        char p[8400];
        if (files_layout && cJSON_IsString(fn)) {
            sp_pathf(p, sizeof p, "%s/%s", dir, fn->valuestring);
            CHECK(sp_path_exists(p), "file_name %s exists", p);
        }
    }
    cJSON_ArrayForEach(it, anns) {
        nann++;
        double id = 0, iid = 0, cat_id = 0, crowd = 0, area = 0, nk = 0;
        CHECK(num(it, "id", &id) && id >= 1, "annotation id >= 1");
        CHECK(num(it, "image_id", &iid) && iid >= 1 && iid <= nimg + 1e9, "image_id");
        CHECK(num(it, "category_id", &cat_id) && cat_id == 1, "category_id");
        CHECK(num(it, "iscrowd", &crowd) && crowd == 0, "iscrowd 0");
        const cJSON *bb = cJSON_GetObjectItemCaseSensitive(it, "bbox");
        double b[4];
        for (int k = 0; k < 4; k++) b[k] = cJSON_GetArrayItem(bb, k)->valuedouble;
        CHECK(b[0] >= 0 && b[1] >= 0 && b[2] >= 0 && b[3] >= 0 && b[0] + b[2] <= W + 1e-3 &&
              b[1] + b[3] <= H + 1e-3, "bbox clipped to the image");
        const cJSON *kp = cJSON_GetObjectItemCaseSensitive(it, "keypoints");
        REQUIRE(cJSON_GetArraySize(kp) == 3 * 478, "keypoint triples");
        int vis = 0;
        for (int k = 0; k < 478; k++) {
            double x = cJSON_GetArrayItem(kp, 3 * k)->valuedouble, y = cJSON_GetArrayItem(kp, 3 * k + 1)->valuedouble;
            int v = (int)cJSON_GetArrayItem(kp, 3 * k + 2)->valuedouble;
            if (v < 0 || v > 2 || (v == 0 && (x != 0 || y != 0))) { CHECK(0, "keypoint %d: v %d at (%g, %g)", k, v, x, y); break; }
            vis += v > 0;
        }
        CHECK(num(it, "num_keypoints", &nk) && (int)nk == vis, "num_keypoints %g vs %d labelled", nk, vis);
        /* RLE: column-major runs covering the image, odd runs are the face */
        const cJSON *seg = cJSON_GetObjectItemCaseSensitive(it, "segmentation");
        const cJSON *counts = cJSON_GetObjectItemCaseSensitive(seg, "counts");
        const cJSON *size = cJSON_GetObjectItemCaseSensitive(seg, "size");
        REQUIRE(cJSON_IsArray(counts) && cJSON_GetArraySize(size) == 2, "RLE segmentation");
        double tot = 0, fg = 0;
        int k = 0;
        const cJSON *c2;
        cJSON_ArrayForEach(c2, counts) {
            tot += c2->valuedouble;
            if (k++ % 2) fg += c2->valuedouble;
        }
        CHECK(tot == W * H, "RLE covers %g of %g pixels", tot, W * H);
        CHECK(num(it, "area", &area) && area == fg && area > 0, "area %g = RLE foreground %g", area, fg);
        if (files_layout && nann == 1) {
            /* decode and compare with the face labels of the masks EXR */
            char p[8400];
            sp_pathf(p, sizeof p, "%s/masks/%06d.exr", dir, (int)id - 1);
            int w, h;
            exr_type ty;
            void *lab = NULL;
            sp_err e;
            REQUIRE(exr_read(p, "label", &w, &h, &ty, &lab, &e) == 0, "%s", e.msg);
            const uint32_t *L = lab;
            int64_t pos = 0, wrong = 0;
            k = 0;
            cJSON_ArrayForEach(c2, counts) {
                for (int64_t q = 0; q < (int64_t)c2->valuedouble; q++, pos++) {
                    int64_t x = pos / h, y = pos % h;
                    wrong += (k % 2) != sp_label_is_face((int)L[y * w + x]);
                }
                k++;
            }
            CHECK(wrong == 0, "RLE decodes to the face labels of the mask: %lld pixels differ", (long long)wrong);
            free(lab);
        }
    }
    cJSON_Delete(c);
    return nann;
}

static void test_files_layout(void)
{
    char ds[4200];
    sp_pathf(ds, sizeof ds, "%s/files", work);
    int rc = gu_run(NULL, "%s %s -n 6 -o %s " SMALL " --set outputs.coco=true --set outputs.label_png=true "
                    "--set outputs.masks=true --set outputs.depth=true --set outputs.mask_behind_hair=true "
                    "--set hair.style=short 2>/dev/null", bin, recipe, ds);
    REQUIRE(rc == 0, "run exit %d", rc);
    CHECK(check_coco(ds, 1) == 6, "6 COCO annotations");

    int brow_hair = 0;
    for (int i = 0; i < 6; i++) {
        char mp[8400], lp[8400];
        sp_pathf(mp, sizeof mp, "%s/masks/%06d.exr", ds, i);
        sp_pathf(lp, sizeof lp, "%s/labels/%06d.png", ds, i);
        int w, h, c, w2, h2;
        exr_type ty;
        void *lab = NULL, *z = NULL, *z_old = NULL, *bh = NULL;
        float *png = NULL;
        sp_err e;
        REQUIRE(exr_read(mp, "label", &w, &h, &ty, &lab, &e) == 0, "%s", e.msg);
        REQUIRE(img_read_float(lp, &w2, &h2, &c, &png, &e) == 0, "%s", e.msg);
        CHECK(w == w2 && h == h2 && c == 1, "label PNG %dx%dx%d", w2, h2, c);
        int diff = 0;
        const uint32_t *L = lab;
        for (int p = 0; p < w * h; p++) {
            diff += (int)(png[p] * 255.0f + 0.5f) != (int)L[p];
            brow_hair += L[p] == SP_LABEL_EYEBROW_HAIR_LEFT || L[p] == SP_LABEL_EYEBROW_HAIR_RIGHT;
        }
        CHECK(diff == 0, "label PNG differs from the masks' label channel in %d pixels", diff);
        CHECK(exr_read(mp, "Z", &w, &h, &ty, &z, &e) == 0, "depth as channel Z: %s", e.msg);
        CHECK(exr_read(mp, "depth.Z", &w, &h, &ty, &z_old, &e) != 0, "no depth.Z any more");
        free(z_old);
        REQUIRE(exr_read(mp, "behind_hair.label", &w, &h, &ty, &bh, &e) == 0, "%s", e.msg);
        const uint32_t *B = bh;
        int bad = 0;
        for (int p = 0; p < w * h; p++) bad += B[p] == SP_LABEL_EYEBROW_HAIR_LEFT || B[p] == SP_LABEL_EYEBROW_HAIR_RIGHT;
        CHECK(bad == 0, "behind-hair layer shows %d brow-hair pixels", bad);
        free(lab);
        free(z);
        free(bh);
        free(png);
    }
    CHECK(brow_hair > 0, "no pixel labelled brow hair in 6 samples");

    /* metadata.jsonl: one line per image, file_name relative to the root */
    char p[8400];
    sp_pathf(p, sizeof p, "%s/metadata.jsonl", ds);
    char *t = gu_read(p, NULL);
    int lines = 0;
    for (char *line = t; line && *line;) {
        char *nl = strchr(line, '\n');
        if (nl) *nl = 0;
        cJSON *j = cJSON_Parse(line);
        const cJSON *fn = cJSON_GetObjectItemCaseSensitive(j, "file_name");
        char f[8400];
        if (cJSON_IsString(fn)) sp_pathf(f, sizeof f, "%s/%s", ds, fn->valuestring);
        CHECK(cJSON_IsString(fn) && sp_path_exists(f), "metadata line %d: file_name", lines);
        cJSON_Delete(j);
        lines++;
        line = nl ? nl + 1 : NULL;
    }
    free(t);
    CHECK(lines == 6, "metadata.jsonl has %d lines", lines);

    /* labels.json: flips are involutions on the right anatomy */
    cJSON *l = read_json(ds, "labels.json");
    REQUIRE(l, "labels.json");
    const cJSON *f478 = cJSON_GetObjectItemCaseSensitive(l, "flip_478");
    const cJSON *f68 = cJSON_GetObjectItemCaseSensitive(l, "flip_68");
    const cJSON *fseg = cJSON_GetObjectItemCaseSensitive(l, "flip_segmentation");
    REQUIRE(cJSON_GetArraySize(f478) == 478 && cJSON_GetArraySize(f68) == 68 &&
            cJSON_GetArraySize(fseg) == SP_LABEL_COUNT, "flip arrays");
#define AT(a, i) ((int)cJSON_GetArrayItem(a, i)->valuedouble)
    int inv = 1, self = 0;
    for (int i = 0; i < 478; i++) {
        inv &= AT(f478, AT(f478, i)) == i;
        self += AT(f478, i) == i;
    }
    CHECK(inv, "flip_478 is its own inverse");
    CHECK(AT(f478, 33) == 263 && AT(f478, 133) == 362 && AT(f478, 468) == 473 && AT(f478, 4) == 4 &&
          AT(f478, 152) == 152, "flip_478 pairs the eye corners and iris centres, keeps nose tip and chin");
    printf("flip_478: %d points on the midline map to themselves\n", self);
    CHECK(AT(f68, 36) == 45 && AT(f68, 0) == 16 && AT(f68, 8) == 8 && AT(f68, 30) == 30, "flip_68 (iBUG)");
    CHECK(AT(fseg, SP_LABEL_IRIS_LEFT) == SP_LABEL_IRIS_RIGHT && AT(fseg, SP_LABEL_NOSE) == SP_LABEL_NOSE,
          "flip_segmentation");
    const cJSON *ig = cJSON_GetObjectItemCaseSensitive(l, "ignore_id");
    CHECK(cJSON_IsNumber(ig) && ig->valuedouble == 255, "ignore_id 255");
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(l, "colours")) == SP_LABEL_COUNT, "a colour per label");
    cJSON_Delete(l);

    /* the card */
    sp_pathf(p, sizeof p, "%s/README.md", ds);
    t = gu_read(p, NULL);
    CHECK(t && strstr(t, "**6 samples**") && strstr(t, "ICT-FaceKit") && strstr(t, "MIT License") &&
          strstr(t, "Apache License 2.0") && strstr(t, "Head yaw") && strstr(t, "Hairstyle") &&
          strstr(t, "sphear_data.open"), "dataset card content");
    free(t);
}

/* splits partition the ids; a sharded run writes the same splits */
static void test_splits(void)
{
    char a[4200], b[4200];
    sp_pathf(a, sizeof a, "%s/splits_a", work);
    sp_pathf(b, sizeof b, "%s/splits_b", work);
    const char *S = "--set image.width=32 --set image.height=32 --set image.spp=1 --set hair.style=bald "
                    "--set dataset.split_val=0.3 --set dataset.split_test=0.3";
    REQUIRE(gu_run(NULL, "%s %s -n 20 -o %s %s 2>/dev/null", bin, recipe, a, S) == 0, "run");
    /* shards leave the splits to finalize */
    REQUIRE(gu_run(NULL, "%s %s -n 20 -o %s %s --shard 0/2 2>/dev/null && %s %s -n 20 -o %s %s --shard 1/2 2>/dev/null"
                   " && %s finalize %s >/dev/null", bin, recipe, b, S, bin, recipe, b, S, bin, b) == 0, "sharded run");
    int seen[20] = {0}, sizes[3] = {0, 0, 0};
    static const char *const names[3] = {"train", "val", "test"};
    for (int q = 0; q < 3; q++) {
        char pa[4300], pb[4300];
        sp_pathf(pa, sizeof pa, "%s/splits/%s.txt", a, names[q]);
        sp_pathf(pb, sizeof pb, "%s/splits/%s.txt", b, names[q]);
        CHECK(gu_same_file(pa, pb), "%s.txt differs between a sharded and an unsharded run", names[q]);
        char *t = gu_read(pa, NULL);
        for (char *s = t; s && *s; s++) {
            int id = atoi(s);
            if (id >= 0 && id < 20) seen[id]++;
            sizes[q]++;
            s = strchr(s, '\n');
            if (!s) break;
        }
        free(t);
    }
    int once = 1;
    for (int i = 0; i < 20; i++) once &= seen[i] == 1;
    CHECK(once, "every sample in exactly one split");
    CHECK(sizes[0] > 0 && sizes[1] > 0 && sizes[2] > 0, "splits %d/%d/%d at 40/30/30 %%", sizes[0], sizes[1], sizes[2]);
    printf("splits of 20 at 0.4/0.3/0.3: %d / %d / %d, same for 2 shards\n", sizes[0], sizes[1], sizes[2]);
}

static void test_webdataset(void)
{
    char ds[4200];
    sp_pathf(ds, sizeof ds, "%s/wds", work);
    REQUIRE(gu_run(NULL, "%s %s -n 6 -o %s " SMALL " --set outputs.coco=true --set dataset.layout=webdataset "
                   "--set dataset.shard_size=4 --set outputs.label_png=true --set hair.style=short 2>/dev/null",
                   bin, recipe, ds) == 0, "webdataset run");
    CHECK(check_coco(ds, 0) == 6, "webdataset COCO has all 6 samples");
    /* the same samples as the files layout: keypoints equal */
    char fa[4200];
    sp_pathf(fa, sizeof fa, "%s/files", work);
    cJSON *x = read_json(ds, "coco_keypoints.json"), *y = read_json(fa, "coco_keypoints.json");
    REQUIRE(x && y, "both COCO files");
    const cJSON *ax = cJSON_GetObjectItemCaseSensitive(x, "annotations"), *ay = cJSON_GetObjectItemCaseSensitive(y, "annotations");
    int same = cJSON_GetArraySize(ax) == cJSON_GetArraySize(ay);
    for (int i = 0; same && i < cJSON_GetArraySize(ax); i++)
        same = cJSON_Compare(cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(ax, i), "keypoints"),
                             cJSON_GetObjectItemCaseSensitive(cJSON_GetArrayItem(ay, i), "keypoints"), 1);
    CHECK(same, "webdataset and files layouts give the same COCO keypoints");
    cJSON_Delete(x);
    cJSON_Delete(y);
}

/* Webdataset splits: drawn per shard, so every shard holds one split, listed in
 * shards-{train,val,test}.txt; finalize cross-checks the shard manifests against the records. */
static void test_wds_splits(void)
{
    char d[4200];
    sp_pathf(d, sizeof d, "%s/wds_splits", work);
    const char *S = "--set image.width=32 --set image.height=32 --set image.spp=1 --set hair.style=bald "
                    "--set dataset.split_val=0.3 --set dataset.split_test=0.3 "
                    "--set dataset.layout=webdataset --set dataset.shard_size=2";
    REQUIRE(gu_run(NULL, "%s %s -n 24 -o %s %s --shard 0/2 2>/dev/null && %s %s -n 24 -o %s %s --shard 1/2 2>/dev/null"
                   " && %s finalize %s >/dev/null", bin, recipe, d, S, bin, recipe, d, S, bin, d) == 0,
            "sharded webdataset run + finalize");
    static const char *const names[3] = {"train", "val", "test"};
    int in_list[12] = {0}, nonempty = 0;
    for (int q = 0; q < 3; q++) {
        char p[4300];
        sp_pathf(p, sizeof p, "%s/shards-%s.txt", d, names[q]);
        char *t = gu_read(p, NULL);
        REQUIRE(t, "%s missing", p);
        int lines = 0;
        for (char *s = t; *s; s++) {
            int sh = -1;
            CHECK(sscanf(s, "shards/shard-%06d.tar", &sh) == 1 && sh >= 0 && sh < 12, "%s: bad line '%.20s'", p, s);
            if (sh >= 0 && sh < 12) {
                in_list[sh]++;
                char f[4400];
                sp_pathf(f, sizeof f, "%s/shards/shard-%06d.tar", d, sh);
                CHECK(sp_path_exists_file(f), "%s lists %s, which does not exist", p, f);
            }
            lines++;
            s = strchr(s, '\n');
            if (!s) break;
        }
        nonempty += lines > 0;
        free(t);
        /* every sample of split q lives in a shard of shards/q.txt */
        sp_pathf(p, sizeof p, "%s/splits/%s.txt", d, names[q]);
        char *ids = gu_read(p, NULL), l2[4300];
        sp_pathf(l2, sizeof l2, "%s/shards-%s.txt", d, names[q]);
        char *sl = gu_read(l2, NULL);
        for (char *s = ids; s && *s; s++) {
            char want[64];
            snprintf(want, sizeof want, "shards/shard-%06d.tar\n", atoi(s) / 2);
            CHECK(sl && strstr(sl, want), "sample %d of %s is in %s, not listed in shards-%s.txt", atoi(s),
                  names[q], want, names[q]);
            s = strchr(s, '\n');
            if (!s) break;
        }
        free(ids);
        free(sl);
    }
    int once = 1;
    for (int i = 0; i < 12; i++) once &= in_list[i] == 1;
    CHECK(once, "every shard in exactly one split's list");
    CHECK(nonempty >= 2, "12 shards at 40/30/30 %% fall into %d splits (expected >= 2)", nonempty);
    char p[4300];
    sp_pathf(p, sizeof p, "%s/README.md", d);
    char *card = gu_read(p, NULL);
    CHECK(card && strstr(card, "drawn per shard") && strstr(card, "shards-train.txt"), "the card names the shard lists");
    free(card);

    /* a shard manifest line that disagrees with its record: finalize exits 5 naming it */
    sp_pathf(p, sizeof p, "%s/manifest.shard-1-of-2.jsonl", d);
    size_t len = 0;
    char *man = gu_read(p, &len);
    REQUIRE(man && len > 10, "shard manifest");
    char *crc = strstr(man, "\"crc32\"");
    REQUIRE(crc, "a crc32 in the shard manifest");
    char *digit = strpbrk(crc + 8, "0123456789abcdef");
    REQUIRE(digit, "a crc digit");
    *digit = *digit == '0' ? '1' : '0';
    FILE *f = fopen(p, "wb");
    REQUIRE(f && fwrite(man, 1, len, f) == len && fclose(f) == 0, "rewrite %s", p);
    char out[4300];
    sp_pathf(out, sizeof out, "%s/finalize.out", work);
    int rc = gu_run(NULL, "%s finalize %s >%s 2>&1", bin, d, out);
    CHECK(rc == 5, "finalize with an inconsistent shard manifest exits %d, expected 5", rc);
    char *o = gu_read(out, NULL);
    CHECK(o && strstr(o, "manifest.shard-1-of-2.jsonl line 1") && strstr(o, "differs from its record"),
          "finalize names the disagreeing manifest line: %s", o ? o : "(no output)");
    free(o);
    free(man);
    /* rerunning the shard (complete: nothing to make) rewrites its manifest; finalize passes */
    CHECK(gu_run(NULL, "%s %s -n 24 -o %s %s --shard 1/2 2>/dev/null && %s finalize %s >/dev/null", bin,
                 recipe, d, S, bin, d) == 0, "rerun of the shard, then finalize");
}

int main(void)
{
    bin = sp_test_need_env("SPHEAR_BIN");
    const char *src = sp_test_need_env("SPHEAR_SOURCE_DIR");
    sp_test_need_env("SPHEAR_MODEL");
    static char rp[4096];
    snprintf(rp, sizeof rp, "%s/recipes/quickstart.toml", src);
    recipe = rp;
    snprintf(work, sizeof work, "test_gen_exports");
    gu_run(NULL, "rm -rf %s", work);
    sp_err e;
    REQUIRE(sp_mkdirs(work, &e) == 0, "%s", e.msg);
    test_files_layout();
    test_splits();
    test_webdataset();
    test_wds_splits();
    int r = sp_test_result();
    if (r == 0) gu_run(NULL, "rm -rf %s", work);
    return r;
}
