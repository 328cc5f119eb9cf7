/* dataset: the run loop, resume, shards, manifest, lock file and exports; see dataset.h.
 *
 * The loop is sequential over samples; parallelism is inside the render (tiles over the
 * device's thread pool), so the bytes never depend on the thread count and memory stays one
 * sample's worth. A sample's files are written in the order image, masks, annotation, record:
 * the record is the commit point. */
#include "dataset.h"

#include <cJSON.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "hm.h"
#include "jw.h"
#include "lmk.h"
#include "pipeline.h"
#include "progress.h"
#include "sample.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "tarw.h"
#include "write.h"

int ds_find_model(const char *explicit_path, char *out, size_t n, sp_err *err)
{
    const char *env = getenv("SPHEAR_MODEL");
    const char *p = explicit_path && *explicit_path ? explicit_path : env && *env ? env : NULL;
    if (p) {
        snprintf(out, n, "%s", p);
        if (!sp_path_exists(out))
            return sp_err_set(err, "%s: model file not found (build it with 'sphear-gen model build -o %s')", out, out);
        return 0;
    }
    snprintf(out, n, "%s/assets/sphear-head.safetensors", SPHEAR_SOURCE_DIR);
    if (!sp_path_exists(out))
        return sp_err_set(err, "%s: model file not found: run 'bash tools/setup.sh' or "
                          "'sphear-gen model build -o %s', or give --model / $SPHEAR_MODEL", out, out);
    return 0;
}

static int file_crc_hex(const char *path, char out[9], sp_err *err)
{
    uint32_t c;
    if (wr_file_crc(path, &c, err)) return -1;
    snprintf(out, 9, "%08x", c);
    return 0;
}

/* ---- per-run files --------------------------------------------------------------------- */

static int write_lock(const rcp_recipe *r, const char *dir, uint64_t seed, const char *model_path,
                      sp_err *err)
{
    char crc[9];
    if (file_crc_hex(model_path, crc, err)) return -1;
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) return sp_err_set(err, "out of memory");
    fprintf(f, "# sphear-gen %s resolved recipe (from %s)\n", SPHEAR_VERSION, rcp_path(r));
    fprintf(f, "# engine_version = \"%s\"\n# model_crc32 = \"%s\"\n# run_seed = %llu\n",
            SPHEAR_VERSION, crc, (unsigned long long)seed);
    rcp_write_resolved(r, f);
    fclose(f);
    char path[4096];
    sp_pathf(path, sizeof path, "%s/recipe.lock.toml", dir);
    /* An existing lock from a different recipe means this is not a resume of the same run. */
    char *old = NULL;
    size_t oldlen = 0;
    if (sp_path_exists(path)) {
        sp_err e2;
        if (sp_file_read_all(path, &old, &oldlen, &e2) == 0 &&
            (oldlen != len || memcmp(old, text, len) != 0)) {
            free(old);
            free(text);
            return sp_err_set(err, "%s: this directory holds a dataset of a different recipe, seed "
                              "or model; choose another -o or remove it", path);
        }
        free(old);
    }
    int rc = sp_file_write_atomic(path, text, len, err);
    free(text);
    return rc;
}

static int write_labels(const char *dir, sp_err *err)
{
    jw w;
    jw_init(&w);
    jw_obj_begin(&w);
    jw_key(&w, "segmentation");
    jw_obj_begin(&w);
    for (int i = 0; i < SP_LABEL_COUNT; i++) {
        char k[8];
        snprintf(k, sizeof k, "%d", i);
        jw_key(&w, k);
        jw_str(&w, sp_label_name(i));
    }
    jw_obj_end(&w);
    jw_key(&w, "visibility");
    jw_obj_begin(&w);
    jw_key(&w, "0");
    jw_str(&w, "visible");
    jw_key(&w, "1");
    jw_str(&w, "occluded by the head itself");
    jw_key(&w, "2");
    jw_str(&w, "occluded by hair (scalp hair, eyebrows, eyelashes, facial hair)");
    jw_key(&w, "3");
    jw_str(&w, "outside the image or behind the camera");
    jw_obj_end(&w);
    jw_key(&w, "landmark_groups");
    jw_obj_begin(&w);
    for (const lmk_group *g = lmk_groups(); g->name; g++) {
        jw_key(&w, g->name);
        jw_arr_begin(&w);
        for (int k = 0; k < g->count; k++) jw_int(&w, g->index[k]);
        jw_arr_end(&w);
    }
    jw_obj_end(&w);
    jw_key(&w, "ibug68_from_facemesh");
    jw_arr_begin(&w);
    for (int k = 0; k < LMK_IBUG68_COUNT; k++) jw_int(&w, lmk_ibug68(k));
    jw_arr_end(&w);
    jw_obj_end(&w);
    jw_newline(&w);
    char path[4096];
    sp_pathf(path, sizeof path, "%s/labels.json", dir);
    int rc = jw_ok(&w) ? sp_file_write_atomic(path, w.buf, w.len, err) : sp_err_set(err, "out of memory");
    jw_free(&w);
    return rc;
}

/* ---- records --------------------------------------------------------------------------- */

/* 1 if sample idx is complete: its record parses and every listed file has its CRC. */
static int sample_done(const char *dir, uint64_t idx)
{
    char path[4096];
    sp_pathf(path, sizeof path, "%s/records/%06llu.json", dir, (unsigned long long)idx);
    char *text = NULL;
    sp_err e;
    if (!sp_path_exists(path) || sp_file_read_all(path, &text, NULL, &e)) return 0;
    cJSON *j = cJSON_Parse(text);
    free(text);
    if (!j) return 0;
    int ok = 1;
    cJSON *crcs = cJSON_GetObjectItemCaseSensitive(j, "crc32");
    if (!cJSON_IsObject(crcs)) ok = 0;
    cJSON *it;
    cJSON_ArrayForEach(it, crcs) {
        if (!ok) break;
        char fp[4096], hex[9];
        sp_pathf(fp, sizeof fp, "%s/%s", dir, it->string);
        if (!cJSON_IsString(it) || file_crc_hex(fp, hex, &e) || strcmp(hex, it->valuestring)) ok = 0;
    }
    cJSON_Delete(j);
    return ok;
}

typedef struct rec_file {
    char name[256];
    uint32_t crc;
} rec_file;

static int write_record(const char *dir, const smp_sample *s, const rec_file *files, int nfiles,
                        sp_err *err)
{
    jw w;
    jw_init(&w);
    char id[32], seed[32];
    snprintf(id, sizeof id, "%06llu", (unsigned long long)s->index);
    snprintf(seed, sizeof seed, "0x%016llx", (unsigned long long)s->seed);
    jw_obj_begin(&w);
    jw_key(&w, "id");
    jw_str(&w, id);
    jw_key(&w, "index");
    jw_int(&w, (int64_t)s->index);
    jw_key(&w, "seed");
    jw_str(&w, seed);
    jw_key(&w, "files");
    jw_arr_begin(&w);
    for (int i = 0; i < nfiles; i++) jw_str(&w, files[i].name);
    jw_arr_end(&w);
    jw_key(&w, "crc32");
    jw_obj_begin(&w);
    for (int i = 0; i < nfiles; i++) {
        char hex[9];
        snprintf(hex, sizeof hex, "%08x", files[i].crc);
        jw_key(&w, files[i].name);
        jw_str(&w, hex);
    }
    jw_obj_end(&w);
    jw_obj_end(&w);
    jw_newline(&w);
    char path[4096];
    sp_pathf(path, sizeof path, "%s/records/%06llu.json", dir, (unsigned long long)s->index);
    int rc = jw_ok(&w) ? sp_file_write_atomic(path, w.buf, w.len, err) : sp_err_set(err, "out of memory");
    jw_free(&w);
    return rc;
}

/* manifest.jsonl: the records of 0..n-1 that exist, in index order. */
static int write_manifest(const char *dir, int64_t n, int64_t *missing, sp_err *err)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) return sp_err_set(err, "out of memory");
    *missing = 0;
    for (int64_t i = 0; i < n; i++) {
        char path[4096], *rec = NULL;
        size_t rl = 0;
        sp_err e;
        sp_pathf(path, sizeof path, "%s/records/%06lld.json", dir, (long long)i);
        if (!sp_path_exists(path) || sp_file_read_all(path, &rec, &rl, &e)) {
            (*missing)++;
            continue;
        }
        fwrite(rec, 1, rl, f);
        free(rec);
    }
    fclose(f);
    char path[4096];
    sp_pathf(path, sizeof path, "%s/manifest.jsonl", dir);
    int rc = sp_file_write_atomic(path, text ? text : "", len, err);
    free(text);
    return rc;
}

/* COCO keypoints from the annotations of 0..n-1 (FaceMesh's 478 points, v = 2 visible,
 * 1 labelled but occluded, 0 outside). */
static int write_coco(const char *dir, int64_t n, sp_err *err)
{
    jw w;
    jw_init(&w);
    jw_obj_begin(&w);
    jw_key(&w, "info");
    jw_obj_begin(&w);
    jw_key(&w, "description");
    jw_str(&w, "sphear-gen synthetic faces, 478 MediaPipe FaceMesh keypoints");
    jw_obj_end(&w);
    jw_key(&w, "categories");
    jw_arr_begin(&w);
    jw_obj_begin(&w);
    jw_key(&w, "id");
    jw_int(&w, 1);
    jw_key(&w, "name");
    jw_str(&w, "face");
    jw_key(&w, "supercategory");
    jw_str(&w, "person");
    jw_key(&w, "keypoints");
    jw_arr_begin(&w);
    for (int i = 0; i < HM_N_LANDMARKS; i++) {
        char b[16];
        snprintf(b, sizeof b, "fm%03d", i);
        jw_str(&w, b);
    }
    jw_arr_end(&w);
    jw_key(&w, "skeleton");
    jw_arr_begin(&w);
    jw_arr_end(&w);
    jw_obj_end(&w);
    jw_arr_end(&w);
    jw_key(&w, "images");
    jw_arr_begin(&w);
    jw w2; /* the annotations array, filled in the same pass */
    jw_init(&w2);
    jw_arr_begin(&w2);
    for (int64_t i = 0; i < n; i++) {
        char path[4096], *text = NULL;
        sp_err e;
        sp_pathf(path, sizeof path, "%s/annotations/%06lld.json", dir, (long long)i);
        if (!sp_path_exists(path) || sp_file_read_all(path, &text, NULL, &e)) continue;
        cJSON *j = cJSON_Parse(text);
        free(text);
        if (!j) continue;
        const cJSON *img = cJSON_GetObjectItemCaseSensitive(j, "image");
        const cJSON *wd = cJSON_GetObjectItemCaseSensitive(j, "width");
        const cJSON *ht = cJSON_GetObjectItemCaseSensitive(j, "height");
        const cJSON *lm = cJSON_GetObjectItemCaseSensitive(j, "landmarks_2d");
        const cJSON *vis = cJSON_GetObjectItemCaseSensitive(j, "visibility");
        const cJSON *box = cJSON_GetObjectItemCaseSensitive(j, "face_box");
        if (cJSON_IsString(img) && cJSON_IsArray(lm) && cJSON_IsArray(vis) && cJSON_IsArray(box)) {
            jw_obj_begin(&w);
            jw_key(&w, "id");
            jw_int(&w, i);
            jw_key(&w, "file_name");
            jw_str(&w, img->valuestring);
            jw_key(&w, "width");
            jw_int(&w, (int64_t)wd->valuedouble);
            jw_key(&w, "height");
            jw_int(&w, (int64_t)ht->valuedouble);
            jw_obj_end(&w);
            jw_obj_begin(&w2);
            jw_key(&w2, "id");
            jw_int(&w2, i);
            jw_key(&w2, "image_id");
            jw_int(&w2, i);
            jw_key(&w2, "category_id");
            jw_int(&w2, 1);
            jw_key(&w2, "iscrowd");
            jw_int(&w2, 0);
            float b[4];
            for (int k = 0; k < 4; k++) b[k] = (float)cJSON_GetArrayItem(box, k)->valuedouble;
            float bb[4] = {b[0], b[1], b[2] - b[0], b[3] - b[1]};
            jw_key(&w2, "bbox");
            jw_num_array(&w2, bb, 4, 3);
            jw_key(&w2, "area");
            jw_num(&w2, bb[2] * bb[3], 3);
            jw_key(&w2, "keypoints");
            jw_arr_begin(&w2);
            int nvis = 0;
            for (int k = 0; k < HM_N_LANDMARKS; k++) {
                const cJSON *pt = cJSON_GetArrayItem(lm, k);
                int v = (int)cJSON_GetArrayItem(vis, k)->valuedouble;
                int cv = v == 0 ? 2 : v == 3 ? 0 : 1;
                nvis += cv > 0;
                jw_num(&w2, cJSON_GetArrayItem(pt, 0)->valuedouble, 3);
                jw_num(&w2, cJSON_GetArrayItem(pt, 1)->valuedouble, 3);
                jw_int(&w2, cv);
            }
            jw_arr_end(&w2);
            jw_key(&w2, "num_keypoints");
            jw_int(&w2, nvis);
            jw_obj_end(&w2);
        }
        cJSON_Delete(j);
    }
    jw_arr_end(&w);
    jw_arr_end(&w2);
    jw_key(&w, "annotations");
    jw_raw(&w, w2.buf ? w2.buf : "[]");
    jw_obj_end(&w);
    jw_newline(&w);
    char path[4096];
    sp_pathf(path, sizeof path, "%s/coco_keypoints.json", dir);
    int rc = jw_ok(&w) && jw_ok(&w2) ? sp_file_write_atomic(path, w.buf, w.len, err)
                                     : sp_err_set(err, "out of memory");
    jw_free(&w);
    jw_free(&w2);
    return rc;
}

/* ---- one sample ------------------------------------------------------------------------ */

typedef struct run_ctx {
    const rcp_recipe *r;
    const char *dir;
    pl_pipeline *pl;
    uint8_t *rgb8;
    const char *ext;
    int masks;
} run_ctx;

static int make_sample(run_ctx *c, smp_sample *s, sp_err *err)
{
    const pl_result *res;
    if (pl_run(c->pl, s, &res, err)) return -1;
    rec_file files[4];
    int nf = 0;
    char id[32], path[4096];
    snprintf(id, sizeof id, "%06llu", (unsigned long long)s->index);

    sp_pathf(files[nf].name, sizeof files[nf].name, "images/%s.%s", id, c->ext);
    sp_pathf(path, sizeof path, "%s/%s", c->dir, files[nf].name);
    pl_display(c->pl, res->frame, 0, c->rgb8);
    if (wr_image(path, res, c->rgb8, (int)rcp_int(c->r, "image.jpeg_quality"), &files[nf].crc, err))
        return -1;
    nf++;
    if (c->masks) {
        sp_pathf(files[nf].name, sizeof files[nf].name, "masks/%s.exr", id);
        sp_pathf(path, sizeof path, "%s/%s", c->dir, files[nf].name);
        if (wr_masks(path, res, c->r, &files[nf].crc, err)) return -1;
        nf++;
    }
    jw w;
    jw_init(&w);
    wr_annotation(&w, res, c->r, files[0].name);
    sp_pathf(files[nf].name, sizeof files[nf].name, "annotations/%s.json", id);
    sp_pathf(path, sizeof path, "%s/%s", c->dir, files[nf].name);
    int rc = jw_ok(&w) ? wr_bytes(path, w.buf, w.len, &files[nf].crc, err) : sp_err_set(err, "out of memory");
    jw_free(&w);
    if (rc) return -1;
    nf++;
    return write_record(c->dir, s, files, nf, err);
}

int ds_run(const rcp_recipe *r, const ds_opts *o, sp_err *err)
{
    char dir[4096], model_path[4096];
    if (o->out_dir) snprintf(dir, sizeof dir, "%s", o->out_dir);
    else snprintf(dir, sizeof dir, "out/%s", rcp_string(r, "dataset.name"));
    if (strlen(dir) > 3000) return sp_err_set(err, "%.60s...: output directory path too long", dir);
    int64_t n = o->count >= 0 ? o->count : rcp_int(r, "dataset.count");
    uint64_t seed = (uint64_t)(o->have_seed ? o->seed : rcp_int(r, "dataset.seed"));
    int sk = o->shard_k, sn = o->shard_n > 1 ? o->shard_n : 1;
    if (o->only >= n) return sp_err_set(err, "--only %lld: outside 0..%lld (-n %lld)", (long long)o->only,
                                        (long long)(n - 1), (long long)n);
    if (!strcmp(rcp_string(r, "dataset.layout"), "webdataset"))
        return sp_err_set(err, "dataset.layout = \"webdataset\": not available yet in this build; "
                          "use \"files\"");

    if (ds_find_model(o->model_path, model_path, sizeof model_path, err)) return -1;
    hm_model *m = NULL;
    if (hm_model_load(model_path, &m, err)) return -1;

    char sub[4096];
    const char *subs[] = {"", "/images", "/annotations", "/records", "/masks"};
    int masks = rcp_bool(r, "outputs.masks");
    for (int i = 0; i < (masks ? 5 : 4); i++) {
        sp_pathf(sub, sizeof sub, "%s%s", dir, subs[i]);
        if (sp_mkdirs(sub, err)) { hm_model_free(m); return -1; }
    }
    if (write_lock(r, dir, seed, model_path, err) || write_labels(dir, err)) {
        hm_model_free(m);
        return -1;
    }

    run_ctx c = {r, dir, NULL, NULL, NULL, masks};
    const char *fmt = rcp_string(r, "image.format");
    c.ext = !strcmp(fmt, "jpeg") ? "jpg" : fmt;
    c.pl = pl_new(r, m, o->threads, err);
    int w = (int)rcp_int(r, "image.width"), h = (int)rcp_int(r, "image.height");
    c.rgb8 = malloc((size_t)w * (size_t)h * 4);
    smp_sample s;
    int rc = 0;
    if (!c.pl || !c.rgb8 || smp_init(&s, r, err)) {
        if (c.pl && !c.rgb8) sp_err_set(err, "out of memory");
        pl_free(c.pl);
        free(c.rgb8);
        hm_model_free(m);
        return -1;
    }

    int64_t todo = 0;
    for (int64_t i = 0; i < n; i++)
        if ((o->only < 0 || i == o->only) && i % sn == sk) todo++;
    progress pr;
    progress_start(&pr, "sphear-gen", todo);
    for (int64_t i = 0; i < n && rc == 0; i++) {
        if (o->only >= 0 && i != o->only) continue;
        if (i % sn != sk) continue;
        if (o->only < 0 && sample_done(dir, (uint64_t)i)) {
            progress_step(&pr, 1);
            continue;
        }
        if (smp_draw(&s, seed, (uint64_t)i, err) || make_sample(&c, &s, err)) {
            sp_err_prefix(err, "sample %lld", (long long)i);
            rc = -1;
            break;
        }
        progress_step(&pr, 0);
    }
    progress_finish(&pr);
    if (rc == 0) {
        int64_t missing = 0;
        rc = write_manifest(dir, n, &missing, err);
        if (rc == 0 && missing > 0 && sn > 1)
            fprintf(stderr, "sphear-gen: manifest lists %lld of %lld samples; the other shards "
                    "complete it\n", (long long)(n - missing), (long long)n);
        if (rc == 0 && rcp_bool(r, "outputs.coco")) rc = write_coco(dir, n, err);
    }
    smp_free(&s);
    pl_free(c.pl);
    free(c.rgb8);
    hm_model_free(m);
    return rc;
}
