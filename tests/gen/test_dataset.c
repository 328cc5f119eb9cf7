/* End to end: the real sphear-gen binary on a tiny recipe with the real model, renderer and
 * writers. Asserts determinism (threads, shards, --only, repeat), resume after SIGKILL, that
 * every file decodes with the libraries a user would use and agrees with the annotation,
 * and that bad input is answered with an error naming what was wrong. */
#include <cJSON.h>
#include <math.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include "exr.h"
#include "gen_util.h"
#include "img.h"

static const char *bin;
static char root[4096];

static const char recipe_text[] =
    "[dataset]\nname = \"tiny\"\ncount = 4\nseed = 7\n"
    "[image]\nwidth = 96\nheight = 96\nspp = 4\nmax_depth = 3\n"
    "[outputs]\nmasks = true\ndepth = true\nnormals = true\nlandmarks_68 = true\ncoco = true\n"
    "[head]\nexpression = { choice = [\"neutral\", \"smile\", \"surprise\"] }\n"
    "yaw_deg = { uniform = [-25, 25] }\n"
    "[camera]\nyaw_deg = { uniform = [-15, 15] }\n";

static int run_tiny(const char *dir, const char *extra)
{
    return gu_run(NULL, "%s %s/tiny.toml -o %s/%s %s", bin, root, root, dir, extra);
}

static void check_same_run(const char *a, const char *b, const char *what)
{
    char pa[4096], pb[4096];
    sp_pathf(pa, sizeof pa, "%s/%s", root, a);
    sp_pathf(pb, sizeof pb, "%s/%s", root, b);
    static const char *const subs[] = {"images", "annotations", "masks", "records"};
    for (int i = 0; i < 4; i++) {
        int n = gu_same_dir(pa, pb, subs[i]);
        CHECK(n == 4, "%s: %s/%s has %d identical files, expected 4", what, b, subs[i], n);
    }
    char ma[4200], mb[4200];
    sp_pathf(ma, sizeof ma, "%s/manifest.jsonl", pa);
    sp_pathf(mb, sizeof mb, "%s/manifest.jsonl", pb);
    CHECK(gu_same_file(ma, mb), "%s: manifest differs", what);
}

static void check_decodes(const char *dir)
{
    for (int i = 0; i < 4; i++) {
        char p[4200];
        sp_pathf(p, sizeof p, "%s/%s/annotations/%06d.json", root, dir, i);
        size_t len;
        char *t = gu_read(p, &len);
        REQUIRE(t, "missing %s", p);
        cJSON *j = cJSON_Parse(t);
        free(t);
        REQUIRE(j, "%s does not parse", p);
        cJSON *lm = cJSON_GetObjectItem(j, "landmarks_2d");
        cJSON *l3 = cJSON_GetObjectItem(j, "landmarks_3d");
        cJSON *vis = cJSON_GetObjectItem(j, "visibility");
        CHECK(cJSON_GetArraySize(lm) == 478 && cJSON_GetArraySize(l3) == 478 &&
                  cJSON_GetArraySize(vis) == 478, "478 landmarks in %s", p);
        CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(j, "landmarks_68")) == 68, "68 subset");
        cJSON *cam = cJSON_GetObjectItem(j, "camera");
        cJSON *K = cJSON_GetObjectItem(cam, "K");
        double fx = cJSON_GetArrayItem(cJSON_GetArrayItem(K, 0), 0)->valuedouble;
        double cx = cJSON_GetArrayItem(cJSON_GetArrayItem(K, 0), 2)->valuedouble;
        double fy = cJSON_GetArrayItem(cJSON_GetArrayItem(K, 1), 1)->valuedouble;
        double cy = cJSON_GetArrayItem(cJSON_GetArrayItem(K, 1), 2)->valuedouble;
        /* 2D = K * 3D (camera space) for every landmark */
        double worst = 0;
        int nvisible = 0;
        for (int k = 0; k < 478; k++) {
            cJSON *a = cJSON_GetArrayItem(l3, k), *b = cJSON_GetArrayItem(lm, k);
            double X = cJSON_GetArrayItem(a, 0)->valuedouble, Y = cJSON_GetArrayItem(a, 1)->valuedouble,
                   Z = cJSON_GetArrayItem(a, 2)->valuedouble;
            double u = fx * X / Z + cx, v = fy * Y / Z + cy;
            double d = hypot(u - cJSON_GetArrayItem(b, 0)->valuedouble, v - cJSON_GetArrayItem(b, 1)->valuedouble);
            if (d > worst) worst = d;
            nvisible += cJSON_GetArrayItem(vis, k)->valueint == 0;
        }
        CHECK(worst < 0.05, "landmarks_2d = K landmarks_3d within 0.05 px (worst %.4f)", worst);
        CHECK(nvisible > 200, "a near-frontal face shows most landmarks (%d visible)", nvisible);

        /* the image decodes to the annotation's size */
        int w, h, c;
        float *px;
        sp_err err;
        char ip[4200];
        sp_pathf(ip, sizeof ip, "%s/%s/%s", root, dir, cJSON_GetObjectItem(j, "image")->valuestring);
        REQUIRE(img_read_float(ip, &w, &h, &c, &px, &err) == 0, "%s", err.msg);
        CHECK(w == 96 && h == 96 && c == 3, "image %dx%dx%d", w, h, c);
        double mean = 0;
        for (int k = 0; k < w * h * c; k++) mean += px[k];
        mean /= w * h * c;
        CHECK(mean > 0.02 && mean < 0.98, "image is neither black nor white (mean %.3f)", mean);
        free(px);
        /* the mask decodes; its label plane has a face where the landmarks are */
        sp_pathf(ip, sizeof ip, "%s/%s/masks/%06d.exr", root, dir, i);
        void *lab;
        exr_type ty;
        REQUIRE(exr_read(ip, "label", &w, &h, &ty, &lab, &err) == 0, "%s", err.msg);
        CHECK(ty == EXR_T_UINT && w == 96, "label channel uint");
        cJSON *nose = cJSON_GetArrayItem(lm, 1);
        int nx = (int)cJSON_GetArrayItem(nose, 0)->valuedouble, ny = (int)cJSON_GetArrayItem(nose, 1)->valuedouble;
        if (nx >= 0 && ny >= 0 && nx < 96 && ny < 96)
            CHECK(((uint32_t *)lab)[ny * 96 + nx] != 0, "nose tip pixel is on the head");
        free(lab);
        /* depth at visible landmarks agrees with their camera-space z */
        void *dep;
        REQUIRE(exr_read(ip, "Z", &w, &h, &ty, &dep, &err) == 0, "%s", err.msg);
        int agree = 0, tested = 0;
        for (int k = 0; k < 468; k++) {
            if (cJSON_GetArrayItem(vis, k)->valueint != 0) continue;
            cJSON *pt = cJSON_GetArrayItem(lm, k);
            int x = (int)cJSON_GetArrayItem(pt, 0)->valuedouble, y = (int)cJSON_GetArrayItem(pt, 1)->valuedouble;
            double z = cJSON_GetArrayItem(cJSON_GetArrayItem(l3, k), 2)->valuedouble;
            tested++;
            agree += fabs(((float *)dep)[y * 96 + x] - z) < 0.01;
        }
        CHECK(agree * 10 >= tested * 9, "depth within 1 cm of landmark z at %d of %d visible points", agree, tested);
        free(dep);
        cJSON_Delete(j);
    }
}

int main(void)
{
    bin = sp_test_need_env("SPHEAR_BIN");
    snprintf(root, sizeof root, "%s/test_gen_dataset", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s", root, root) == 0, "mkdir");
    char rp[4200];
    sp_pathf(rp, sizeof rp, "%s/tiny.toml", root);
    sp_err err;
    REQUIRE(sp_file_write_atomic(rp, recipe_text, sizeof recipe_text - 1, &err) == 0, "%s", err.msg);

    REQUIRE(run_tiny("a", "--threads 2") == 0, "full run failed");
    check_decodes("a");
    CHECK(run_tiny("b", "--threads 1") == 0, "1-thread run");
    check_same_run("a", "b", "1 vs 2 threads");
    CHECK(run_tiny("c", "--shard 0/2") == 0 && run_tiny("c", "--shard 1/2") == 0, "shards");
    /* shards leave manifest.jsonl and the exports to finalize */
    CHECK(gu_run(NULL, "%s finalize %s/c >/dev/null", bin, root) == 0, "finalize of the shards");
    check_same_run("a", "c", "shards 0/2 + 1/2");
    CHECK(run_tiny("d", "--only 2") == 0, "--only");
    {
        char pa[4200], pd[4200];
        sp_pathf(pa, sizeof pa, "%s/a/images/000002.png", root);
        snprintf(pd, sizeof pd, "%s/d/images/000002.png", root);
        CHECK(gu_same_file(pa, pd), "--only 2 equals sample 2 of the full run");
        sp_pathf(pa, sizeof pa, "%s/a/annotations/000002.json", root);
        snprintf(pd, sizeof pd, "%s/d/annotations/000002.json", root);
        CHECK(gu_same_file(pa, pd), "--only 2 annotation equals the full run's");
        snprintf(pd, sizeof pd, "%s/d/images/000001.png", root);
        CHECK(!sp_path_exists(pd), "--only 2 wrote only sample 2");
    }

    /* resume: kill -9 part-way, run again, compare with the uninterrupted run */
    {
        char out[4200], first[4300], cmd[8400];
        sp_pathf(out, sizeof out, "%s/e", root);
        sp_pathf(first, sizeof first, "%s/records/000000.json", out);
        pid_t pid = fork();
        REQUIRE(pid >= 0, "fork");
        if (pid == 0) {
            sp_pathf(cmd, sizeof cmd, "%s/tiny.toml", root);
            execl(bin, bin, cmd, "-o", out, (char *)NULL);
            _exit(127);
        }
        for (int t = 0; t < 6000 && !sp_path_exists(first); t++) nanosleep(&(struct timespec){0, 10000000}, NULL);
        kill(pid, SIGKILL);
        int st;
        waitpid(pid, &st, 0);
        CHECK(run_tiny("e", "") == 0, "resume run");
        check_same_run("a", "e", "killed + resumed");
    }

    /* COCO export: parses, one image and one 478-keypoint annotation per sample */
    {
        char cp[4200];
        sp_pathf(cp, sizeof cp, "%s/a/coco_keypoints.json", root);
        char *t = gu_read(cp, NULL);
        REQUIRE(t, "missing %s", cp);
        cJSON *j = cJSON_Parse(t);
        free(t);
        REQUIRE(j, "coco_keypoints.json does not parse");
        cJSON *imgs = cJSON_GetObjectItem(j, "images"), *anns = cJSON_GetObjectItem(j, "annotations");
        CHECK(cJSON_GetArraySize(imgs) == 4 && cJSON_GetArraySize(anns) == 4, "4 images and annotations");
        cJSON *a0 = cJSON_GetArrayItem(anns, 0);
        CHECK(a0 && cJSON_GetArraySize(cJSON_GetObjectItem(a0, "keypoints")) == 478 * 3, "478 keypoints x 3");
        cJSON *cat = cJSON_GetArrayItem(cJSON_GetObjectItem(j, "categories"), 0);
        CHECK(cat && cJSON_GetArraySize(cJSON_GetObjectItem(cat, "keypoints")) == 478, "478 keypoint names");
        cJSON_Delete(j);
    }

    /* preview: a contact sheet that decodes to cols x rows tiles */
    {
        char pp[4200];
        sp_pathf(pp, sizeof pp, "%s/sheet.png", root);
        CHECK(gu_run(NULL, "%s preview %s/tiny.toml -n 3 -o %s", bin, root, pp) == 0, "preview");
        int w, h, c;
        float *px;
        sp_err e2;
        if (img_read_float(pp, &w, &h, &c, &px, &e2) == 0) {
            CHECK(w == 2 * 96 && h == 2 * 96, "sheet of 2x2 tiles of 96 px: %dx%d", w, h);
            free(px);
        } else {
            CHECK(0, "%s", e2.msg);
        }
    }

    /* webdataset: tar shards hold the same bytes as the files layout */
    CHECK(run_tiny("w", "--set dataset.layout=webdataset --set dataset.shard_size=3") == 0, "webdataset run");
    {
        char tp[4200], ip[4200];
        sp_pathf(tp, sizeof tp, "%s/w/shards/shard-000001.tar", root);
        size_t len;
        char *tar = gu_read(tp, &len);
        REQUIRE(tar, "missing %s", tp);
        int found = 0;
        for (size_t off = 0; off + 512 <= len && tar[off]; ) {
            size_t sz = strtoul(tar + off + 124, NULL, 8);
            if (!strcmp(tar + off, "000003.png")) {
                sp_pathf(ip, sizeof ip, "%s/a/images/000003.png", root);
                size_t il;
                char *img = gu_read(ip, &il);
                CHECK(img && il == sz && !memcmp(img, tar + off + 512, sz), "shard member equals the file");
                free(img);
                found = 1;
            }
            off += 512 + (sz + 511) / 512 * 512;
        }
        CHECK(found, "000003.png in shard 1");
        free(tar);
    }

    /* repeat run into the same directory: nothing re-rendered, nothing changed */
    CHECK(run_tiny("a", "") == 0, "repeat run");
    check_same_run("a", "b", "repeat");

    /* bad input */
    char ep[4200];
    sp_pathf(ep, sizeof ep, "%s/stderr.txt", root);
    CHECK(gu_run(ep, "%s %s/missing.toml", bin, root) == 3, "missing recipe: exit 3");
    char *msg = gu_read(ep, NULL);
    CHECK(msg && strstr(msg, "missing.toml"), "message names the recipe: %s", msg ? msg : "");
    free(msg);
    CHECK(gu_run(ep, "%s %s/tiny.toml -n abc", bin, root) == 2, "-n abc: exit 2");
    CHECK(gu_run(ep, "%s %s/tiny.toml --shard 2/2", bin, root) == 2, "--shard 2/2: exit 2");
    char bad[4200];
    sp_pathf(bad, sizeof bad, "%s/bad.safetensors", root);
    sp_file_write_atomic(bad, "garbage!garbage!", 16, &err);
    CHECK(gu_run(ep, "%s %s/tiny.toml -o %s/f --model %s", bin, root, root, bad) == 3, "corrupt model: exit 3 (bad input)");
    msg = gu_read(ep, NULL);
    CHECK(msg && strstr(msg, "bad.safetensors"), "message names the model file: %s", msg ? msg : "");
    free(msg);
    return sp_test_result();
}
