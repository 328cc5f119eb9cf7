/* gen.test_view: `sphear-gen view` and vw_write_html on tiny datasets made by the real binary.
 *
 * The sheet is decoded and checked against the annotations read independently (cJSON, OpenEXR):
 * its size is the documented layout, every landmark centre pixel has its visibility colour at
 * the annotated position scaled into its tile, the template tile is black on background; the
 * same samples in the webdataset layout give the same sheet pixels. The HTML viewer's files
 * exist, data.js is JSON after its prefix with the annotation's landmarks, the segmentation
 * overlay has the label colours with transparent background, and overlays are remade only when
 * their masks are newer. Command-line errors exit 2, missing or corrupt datasets exit 3 naming
 * the file. */
#include <cJSON.h>
#include <fcntl.h>
#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

#include "exr.h"
#include "gen_util.h"
#include "img.h"
#include "viewer.h"

#define W 96

static char bin[4096], src[4096], model[4096], root[4096];

static int make_dataset(const char *dir, const char *extra)
{
    return gu_run(NULL,
                  "SPHEAR_MODEL='%s' '%s' '%s/recipes/quickstart.toml' -n 4 -o '%s' --set image.width=%d "
                  "--set image.height=%d --set image.spp=2 --set outputs.depth=true %s >/dev/null",
                  model, bin, src, dir, W, W, extra);
}

static cJSON *read_json(const char *path)
{
    size_t len;
    char *t = gu_read(path, &len);
    cJSON *j = t ? cJSON_Parse(t) : NULL;
    free(t);
    return j;
}

/* Distinct non-zero labels of a masks file, into present[256]. */
static void labels_present(const char *exr, int present[256])
{
    int w, h;
    exr_type t;
    void *d;
    sp_err e;
    REQUIRE(!exr_read(exr, "label", &w, &h, &t, &d, &e), "%s", e.msg);
    for (int p = 0; p < w * h; p++)
        if (((uint32_t *)d)[p] && ((uint32_t *)d)[p] < 256) present[((uint32_t *)d)[p]] = 1;
    free(d);
}

static void px_at(const float *img, int w, int ch, int x, int y, uint8_t out[3])
{
    for (int k = 0; k < 3; k++)
        out[k] = (uint8_t)lroundf(img[((size_t)y * (size_t)w + (size_t)x) * (size_t)ch + (size_t)k] * 255);
}

/* Checks the landmarks of annotation ann_path drawn in cell k of the sheet, and that the rest
 * of the tile is image img_path scaled up; returns how many landmark centres were right. */
static int check_landmarks(const float *img, int iw, int ch, const vw_sheet_layout *l, int k,
                           const char *ann_path, const char *img_path)
{
    cJSON *a = read_json(ann_path);
    REQUIRE(a, "%s does not parse", ann_path);
    const cJSON *lm = cJSON_GetObjectItem(a, "landmarks_2d"), *vis = cJSON_GetObjectItem(a, "visibility");
    int n = cJSON_GetArraySize(lm);
    REQUIRE(n == 478 && cJSON_GetArraySize(vis) == n, "%s: 478 landmarks", ann_path);
    int x0, y0, right = 0, wrong = 0, nvis[4] = {0};
    vw_sheet_tile(l, k, 0, &x0, &y0);
    int *px = malloc(sizeof(int) * 2 * (size_t)n), *vv = malloc(sizeof(int) * (size_t)n);
    for (int i = 0; i < n; i++) {
        const cJSON *p = cJSON_GetArrayItem(lm, i);
        vv[i] = cJSON_GetArrayItem(vis, i)->valueint;
        nvis[vv[i] & 3]++;
        px[2 * i] = x0 + (int)floor(cJSON_GetArrayItem(p, 0)->valuedouble * l->scale);
        px[2 * i + 1] = y0 + (int)floor(cJSON_GetArrayItem(p, 1)->valuedouble * l->scale);
    }
    for (int i = 0; i < n; i++) {
        if (vv[i] > 2) continue;
        uint8_t got[3];
        px_at(img, iw, ch, px[2 * i], px[2 * i + 1], got);
        int ok = 0; /* its colour, or that of another landmark centred on the same pixel */
        for (int j = 0; j < n && !ok; j++) {
            if (vv[j] > 2 || px[2 * j] != px[2 * i] || px[2 * j + 1] != px[2 * i + 1]) continue;
            uint8_t c[3];
            vw_vis_colour(vv[j], c);
            ok = !memcmp(c, got, 3);
        }
        if (ok) right++;
        else if (wrong++ < 5)
            fprintf(stderr, "landmark %d (vis %d) at sheet (%d, %d) is %d %d %d\n", i, vv[i], px[2 * i],
                    px[2 * i + 1], got[0], got[1], got[2]);
    }
    fprintf(stderr, "%s: visibility %d/%d/%d/%d, %d centres right, %d wrong\n", ann_path, nvis[0],
            nvis[1], nvis[2], nvis[3], right, wrong);
    /* nothing but the dots: away from them (and the id in the top band) the tile is the image */
    int tw = l->tile_w, th = l->tile_h, iw2, ih2, ich, others = 0;
    unsigned char *dot = calloc((size_t)tw * (size_t)th, 1);
    for (int i = 0; i < n; i++)
        for (int dy = -VW_DOT; vv[i] <= 2 && dy <= VW_DOT; dy++)
            for (int dx = -VW_DOT; dx <= VW_DOT; dx++) {
                int x = px[2 * i] - x0 + dx, y = px[2 * i + 1] - y0 + dy;
                if (x >= 0 && y >= 0 && x < tw && y < th) dot[y * tw + x] = 1;
            }
    float *im;
    sp_err e;
    REQUIRE(!img_read_float(img_path, &iw2, &ih2, &ich, &im, &e), "%s", e.msg);
    for (int y = 24; y < th; y++)
        for (int x = 0; x < tw; x++) {
            if (dot[y * tw + x]) continue;
            uint8_t pa[3], pb[3];
            px_at(img, iw, ch, x0 + x, y0 + y, pa);
            px_at(im, iw2, ich, x / l->scale, y / l->scale, pb);
            if (memcmp(pa, pb, 3) && others++ < 3)
                fprintf(stderr, "tile pixel (%d, %d) is %d %d %d, the image has %d %d %d\n", x, y, pa[0],
                        pa[1], pa[2], pb[0], pb[1], pb[2]);
        }
    CHECK(others == 0, "%s: %d tile pixels away from the landmarks differ from the image", ann_path, others);
    free(im);
    free(dot);
    CHECK(wrong == 0, "%s: %d landmarks without their visibility colour", ann_path, wrong);
    CHECK(nvis[0] > 100, "%s: a face with visible landmarks", ann_path);
    free(px);
    free(vv);
    cJSON_Delete(a);
    return right;
}

static void test_cli_errors(const char *files)
{
    char err[4200], cmd_out[4200];
    sp_pathf(err, sizeof err, "%s/stderr.txt", root);
    sp_pathf(cmd_out, sizeof cmd_out, "%s/x.png", root);
    CHECK(gu_run(NULL, "'%s' view --help >/dev/null", bin) == 0, "view --help exits 0");
    CHECK(gu_run(err, "'%s' view", bin) == 2, "view without DIR exits 2");
    CHECK(gu_run(err, "'%s' view '%s' -n 0 -o '%s'", bin, files, cmd_out) == 2, "-n 0 exits 2");
    CHECK(gu_run(err, "'%s' view '%s' --only 1,x -o '%s'", bin, files, cmd_out) == 2, "--only 1,x exits 2");
    CHECK(gu_run(err, "'%s' view '%s' -n 2 --only 1 -o '%s'", bin, files, cmd_out) == 2, "-n with --only exits 2");
    CHECK(gu_run(err, "'%s' view '%s' --bogus", bin, files) == 2, "unknown option exits 2");

    struct { const char *args, *names; } in[] = {
        {"'%s/nope'", "nope"},
        {"'%s' --only 99", "records/000099.json"},
    };
    for (size_t i = 0; i < sizeof in / sizeof in[0]; i++) {
        char a[4400];
        snprintf(a, sizeof a, in[i].args, i ? files : root);
        int rc = gu_run(err, "'%s' view %s -o '%s'", bin, a, cmd_out);
        char *msg = gu_read(err, NULL);
        CHECK(rc == 3 && msg && strstr(msg, in[i].names), "view %s: exit %d (want 3) naming %s: %s", a, rc,
              in[i].names, msg ? msg : "");
        free(msg);
    }
    /* corrupt copies: a truncated masks file, a missing labels.json, a damaged record */
    const char *damage[][2] = {
        {"truncate -s 300 '%s/masks/000001.exr'", "masks/000001.exr"},
        {"rm '%s/labels.json'", "labels.json"},
        {"echo '{' > '%s/records/000002.json'", "records/000002.json"},
        {"truncate -s 100 '%s/images/000000.png'", "images/000000.png"},
    };
    for (size_t i = 0; i < sizeof damage / sizeof damage[0]; i++) {
        char bad[4200], how[8400];
        sp_pathf(bad, sizeof bad, "%s/bad%zu", root, i);
        /* without view/, so vw_write_html reads every file again */
        REQUIRE(gu_run(NULL, "rm -rf '%s' && cp -r '%s' '%s' && rm -rf '%s/view'", bad, files, bad, bad) == 0,
                "copy");
        snprintf(how, sizeof how, damage[i][0], bad);
        REQUIRE(gu_run(NULL, "%s", how) == 0, "%s", how);
        int rc = gu_run(err, "'%s' view '%s' -o '%s'", bin, bad, cmd_out);
        char *msg = gu_read(err, NULL);
        CHECK(rc == 3 && msg && strstr(msg, damage[i][1]), "%s: exit %d (want 3) naming %s: %s", how, rc,
              damage[i][1], msg ? msg : "");
        free(msg);
        sp_err e;
        CHECK(vw_write_html(bad, 0, &e) == -1 && e.kind == SP_ERR_INPUT && strstr(e.msg, damage[i][1]),
              "vw_write_html on %s: an input error naming %s: %s", how, damage[i][1], e.msg);
    }
}

static float *read_sheet(const char *path, int *w, int *h, int *ch)
{
    float *d;
    sp_err e;
    REQUIRE(!img_read_float(path, w, h, ch, &d, &e), "%s", e.msg);
    REQUIRE(*ch >= 3, "%s: RGB", path);
    return d;
}

static void test_sheet(const char *files, const char *wds)
{
    char sheet[4200], sheet2[4200];
    sp_pathf(sheet, sizeof sheet, "%s/sheet.png", root);
    sp_pathf(sheet2, sizeof sheet2, "%s/sheet_wds.png", root);
    REQUIRE(gu_run(NULL, "'%s' view '%s' --only 1,3 -o '%s'", bin, files, sheet) == 0, "view --only 1,3");
    REQUIRE(gu_run(NULL, "'%s' view '%s' --only 1,3 -o '%s'", bin, wds, sheet2) == 0, "view (webdataset)");

    int present[256] = {0}, nl = 0;
    char p[4400];
    for (int i = 1; i <= 3; i += 2) {
        sp_pathf(p, sizeof p, "%s/masks/%06d.exr", files, i);
        labels_present(p, present);
    }
    for (int l = 0; l < 256; l++) nl += present[l];
    vw_sheet_layout l;
    vw_sheet_layout_for(2, W, W, nl, &l);
    int w, h, ch;
    float *img = read_sheet(sheet, &w, &h, &ch);
    fprintf(stderr, "sheet %d x %d (layout %d x %d, scale %d, %d labels)\n", w, h, l.width, l.height, l.scale, nl);
    CHECK(w == l.width && h == l.height, "sheet is %d x %d, layout says %d x %d", w, h, l.width, l.height);
    CHECK(l.scale >= 2 && l.tile_w == W * l.scale, "small images are scaled up");
    if (w == l.width && h == l.height) {
        for (int k = 0; k < 2; k++) {
            char ip[4400];
            sp_pathf(p, sizeof p, "%s/annotations/%06d.json", files, 2 * k + 1);
            sp_pathf(ip, sizeof ip, "%s/images/%06d.png", files, 2 * k + 1);
            CHECK(check_landmarks(img, w, ch, &l, k, p, ip) > 300, "most landmarks checked");
        }
        /* template tile: the top-left image pixel is background in these framings */
        int x0, y0, lab;
        exr_type t;
        void *d;
        sp_err e;
        sp_pathf(p, sizeof p, "%s/masks/000001.exr", files);
        REQUIRE(!exr_read(p, "label", &w, &h, &t, &d, &e), "%s", e.msg);
        lab = (int)((uint32_t *)d)[0];
        free(d);
        vw_sheet_tile(&l, 0, 2, &x0, &y0);
        uint8_t c[3];
        px_at(img, l.width, ch, x0 + 1, y0 + 1, c);
        if (!lab) CHECK(!c[0] && !c[1] && !c[2], "template tile is black on background");
        int wb, hb, chb;
        float *img2 = read_sheet(sheet2, &wb, &hb, &chb);
        int same = wb == l.width && hb == l.height && chb == ch &&
                   !memcmp(img, img2, sizeof(float) * (size_t)wb * (size_t)hb * (size_t)ch);
        CHECK(same, "the webdataset layout gives the same sheet as the files layout");
        free(img2);
    }
    free(img);
}

static long long mtime_ns(const char *path)
{
    struct stat st;
    if (stat(path, &st)) return -1;
    return (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec;
}

static void test_html(const char *files, const char *wds)
{
    sp_err e;
    char p[4400];
    REQUIRE(gu_run(NULL, "rm -rf '%s/view'", files) == 0, "rm view"); /* a run may have written it */
    REQUIRE(!vw_write_html(files, 3, &e), "vw_write_html: %s", e.msg);
    const char *need[] = {"index.html", "data.js", "seg/000000.png", "tmpl/000002.png", "depth/000001.png"};
    for (size_t i = 0; i < sizeof need / sizeof need[0]; i++) {
        sp_pathf(p, sizeof p, "%s/view/%s", files, need[i]);
        CHECK(sp_path_exists(p), "%s exists", p);
    }
    sp_pathf(p, sizeof p, "%s/view/seg/000003.png", files);
    CHECK(!sp_path_exists(p), "max_samples 3: no overlay of the 4th sample");
    sp_pathf(p, sizeof p, "%s/view/index.html", files);
    char *html = gu_read(p, NULL);
    CHECK(html && strstr(html, "<script src=\"data.js\">"), "index.html loads data.js");
    free(html);

    sp_pathf(p, sizeof p, "%s/view/data.js", files);
    size_t len;
    char *js = gu_read(p, &len);
    static const char prefix[] = "window.SPHEAR_DATA = ";
    REQUIRE(js && !strncmp(js, prefix, sizeof prefix - 1), "data.js starts with %s", prefix);
    cJSON *d = cJSON_Parse(js + sizeof prefix - 1);
    REQUIRE(d, "data.js is JSON after the prefix");
    const cJSON *samples = cJSON_GetObjectItem(d, "samples");
    CHECK(cJSON_GetArraySize(samples) == 3, "3 samples in data.js");
    CHECK(cJSON_GetObjectItem(d, "count")->valueint == 4, "count of all records");
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(d, "landmark_groups")) > 5, "landmark groups");
    const cJSON *s1 = cJSON_GetArrayItem(samples, 1);
    CHECK(!strcmp(cJSON_GetObjectItem(s1, "id")->valuestring, "000001"), "second sample is 000001");
    sp_pathf(p, sizeof p, "%s/view/%s", files, cJSON_GetObjectItem(s1, "image")->valuestring);
    char ip[4400];
    sp_pathf(ip, sizeof ip, "%s/images/000001.png", files);
    CHECK(gu_same_file(p, ip), "image path relative to view/ is the sample's image: %s", p);
    sp_pathf(p, sizeof p, "%s/annotations/000001.json", files);
    cJSON *a = read_json(p);
    char *x = cJSON_PrintUnformatted(cJSON_GetObjectItem(a, "landmarks_2d"));
    char *y = cJSON_PrintUnformatted(cJSON_GetObjectItem(s1, "landmarks_2d"));
    CHECK(x && y && !strcmp(x, y), "data.js has the annotation's landmarks");
    free(x);
    free(y);
    x = cJSON_PrintUnformatted(cJSON_GetObjectItem(a, "params"));
    y = cJSON_PrintUnformatted(cJSON_GetObjectItem(s1, "params"));
    CHECK(x && y && !strcmp(x, y), "data.js has the annotation's params");
    free(x);
    free(y);
    CHECK(cJSON_IsObject(cJSON_GetObjectItem(s1, "head_pose")), "head pose");
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(s1, "visibility")) == 478, "visibility");
    cJSON_Delete(a);
    cJSON_Delete(d);
    free(js);

    /* the segmentation overlay: label colours, transparent background */
    int w, h, ch, mw, mh;
    float *seg;
    void *lab;
    exr_type t;
    sp_pathf(p, sizeof p, "%s/view/seg/000001.png", files);
    REQUIRE(!img_read_float(p, &w, &h, &ch, &seg, &e), "%s", e.msg);
    sp_pathf(p, sizeof p, "%s/masks/000001.exr", files);
    REQUIRE(!exr_read(p, "label", &mw, &mh, &t, &lab, &e), "%s", e.msg);
    CHECK(w == W && h == W && ch == 4 && mw == W && mh == W, "seg overlay RGBA at the image size");
    int bad = 0, fg = 0;
    for (int q = 0; ch == 4 && q < w * h && mw == w && mh == h; q++) {
        uint32_t l = ((uint32_t *)lab)[q];
        uint8_t c[3], got[4];
        vw_label_colour((int)l, c);
        for (int k = 0; k < 4; k++) got[k] = (uint8_t)lroundf(seg[4 * q + k] * 255);
        if (l) fg++;
        if (l ? (memcmp(c, got, 3) || got[3] != 255) : got[3] != 0) bad++;
    }
    CHECK(bad == 0 && fg > w * h / 10, "seg overlay: %d wrong pixels of %d (%d labelled)", bad, w * h, fg);
    free(seg);
    free(lab);

    /* incremental: nothing remade when up to date; newer masks remake their overlay */
    char o0[4400], o1[4400];
    sp_pathf(o0, sizeof o0, "%s/view/seg/000000.png", files);
    sp_pathf(o1, sizeof o1, "%s/view/seg/000001.png", files);
    long long t0 = mtime_ns(o0), t1 = mtime_ns(o1);
    sp_pathf(p, sizeof p, "%s/masks/000000.exr", files);
    struct timespec ts[2] = {{0, UTIME_OMIT}, {0, 0}};
    ts[1].tv_sec = (time_t)(t0 / 1000000000LL) + 10; /* masks newer than the overlay */
    REQUIRE(!utimensat(AT_FDCWD, p, ts, 0), "utimensat %s", p);
    REQUIRE(!vw_write_html(files, 3, &e), "vw_write_html again: %s", e.msg);
    CHECK(mtime_ns(o1) == t1, "an up-to-date overlay is not rewritten");
    CHECK(mtime_ns(o0) != t0, "an overlay older than its masks is remade");

    /* webdataset: images extracted to view/img/, the same bytes as the files layout's */
    REQUIRE(!vw_write_html(wds, 0, &e), "vw_write_html (webdataset): %s", e.msg);
    sp_pathf(p, sizeof p, "%s/view/img/000003.png", wds);
    sp_pathf(ip, sizeof ip, "%s/images/000003.png", files);
    CHECK(gu_same_file(p, ip), "webdataset image extracted to %s", p);
    sp_pathf(p, sizeof p, "%s/view/depth/000003.png", wds);
    CHECK(sp_path_exists(p), "%s", p);
}

int main(void)
{
    snprintf(bin, sizeof bin, "%s", sp_test_need_env("SPHEAR_BIN"));
    snprintf(src, sizeof src, "%s", sp_test_need_env("SPHEAR_SOURCE_DIR"));
    snprintf(model, sizeof model, "%s", sp_test_need_env("SPHEAR_MODEL"));
    REQUIRE(getcwd(root, sizeof root - 32), "getcwd");
    strcat(root, "/test_view");
    char files[4200], wds[4200];
    sp_pathf(files, sizeof files, "%s/files", root);
    sp_pathf(wds, sizeof wds, "%s/wds", root);
    REQUIRE(gu_run(NULL, "rm -rf '%s' && mkdir -p '%s'", root, root) == 0, "clean %s", root);
    REQUIRE(make_dataset(files, "") == 0, "make the files dataset");
    REQUIRE(make_dataset(wds, "--set dataset.layout=webdataset --set dataset.shard_size=3") == 0,
            "make the webdataset dataset");
    test_cli_errors(files);
    test_sheet(files, wds);
    test_html(files, wds);
    return sp_test_result();
}
