/* dataset: the run loop, resume, shards, manifest, lock file and exports; see dataset.h.
 *
 * The loop is sequential over samples; parallelism is inside the render (tiles over the
 * device's thread pool), so the bytes never depend on the thread count and memory stays one
 * sample's worth. A sample's files are written in the order image, masks, annotation, record:
 * the record is the commit point. */
#include "dataset.h"

#include <cJSON.h>
#include <dirent.h>
#include <signal.h>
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

/* The last file whose CRC was verified: a shard's samples all list the same tar, which is
 * read once, not once per sample. */
typedef struct verified {
    char path[4096], crc[9];
} verified;

/* 1 if sample idx is complete: its record parses and every listed file has its CRC. */
static int sample_done(const char *dir, uint64_t idx, verified *vc)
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
        if (!cJSON_IsString(it)) { ok = 0; break; }
        if (!strcmp(vc->path, fp)) {
            memcpy(hex, vc->crc, sizeof hex);
        } else {
            if (file_crc_hex(fp, hex, &e)) { ok = 0; break; }
            memcpy(vc->path, fp, sizeof vc->path);
            memcpy(vc->crc, hex, sizeof hex);
        }
        if (strcmp(hex, it->valuestring)) ok = 0;
    }
    cJSON_Delete(j);
    return ok;
}

typedef struct rec_file {
    char name[256];
    uint32_t crc;
} rec_file;

/* members (webdataset): the sample's members inside the shard, with their CRCs; else NULL. */
static int write_record(const char *dir, const smp_sample *s, const rec_file *files, int nfiles,
                        const rec_file *members, int nmembers, sp_err *err)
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
    if (members) {
        jw_key(&w, "members");
        jw_obj_begin(&w);
        for (int i = 0; i < nmembers; i++) {
            char hex[9];
            snprintf(hex, sizeof hex, "%08x", members[i].crc);
            jw_key(&w, members[i].name);
            jw_str(&w, hex);
        }
        jw_obj_end(&w);
    }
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
    tarw *tar;              /* webdataset: the shard being written */
    char tar_name[64];      /* "shards/shard-000000.tar" */
} run_ctx;

/* Encodes the sample's files. Layout files: each under its real name. Layout webdataset: the
 * image and masks go through a staging name (the image libraries write files), then all
 * members into the open shard. files[] receives names and CRCs (of the members for a shard). */
static int make_sample(run_ctx *c, smp_sample *s, rec_file *files, int *nfiles, sp_err *err)
{
    const pl_result *res;
    if (pl_run(c->pl, s, &res, err)) return -1;
    int nf = 0;
    char id[32], path[4096];
    snprintf(id, sizeof id, "%06llu", (unsigned long long)s->index);
    const char *tmpl_img = c->tar ? "shards/.stage-%s.%s" : "images/%s.%s";
    const char *tmpl_msk = c->tar ? "shards/.stage-%s.exr" : "masks/%s.exr";

    sp_pathf(files[nf].name, sizeof files[nf].name, tmpl_img, id, c->ext);
    sp_pathf(path, sizeof path, "%s/%s", c->dir, files[nf].name);
    pl_display(c->pl, res->frame, 0, c->rgb8);
    if (wr_image(path, res, c->rgb8, (int)rcp_int(c->r, "image.jpeg_quality"), &files[nf].crc, err))
        return -1;
    nf++;
    if (c->masks) {
        sp_pathf(files[nf].name, sizeof files[nf].name, tmpl_msk, id);
        sp_pathf(path, sizeof path, "%s/%s", c->dir, files[nf].name);
        if (wr_masks(path, res, c->r, &files[nf].crc, err)) return -1;
        nf++;
    }
    char img_name[64];
    sp_pathf(img_name, sizeof img_name, c->tar ? "%s.%s" : "images/%s.%s", id, c->ext);
    jw w;
    jw_init(&w);
    wr_annotation(&w, res, c->r, img_name);
    int rc = 0;
    if (!jw_ok(&w)) rc = sp_err_set(err, "out of memory");
    if (!c->tar) {
        sp_pathf(files[nf].name, sizeof files[nf].name, "annotations/%s.json", id);
        sp_pathf(path, sizeof path, "%s/%s", c->dir, files[nf].name);
        if (!rc) rc = wr_bytes(path, w.buf, w.len, &files[nf].crc, err);
        nf++;
    } else if (!rc) {
        /* shard members: NNNNNN.png, NNNNNN.exr (staged files, removed after), NNNNNN.json */
        for (int k = 0; k < nf && !rc; k++) {
            char *data = NULL;
            size_t len = 0;
            sp_pathf(path, sizeof path, "%s/%s", c->dir, files[k].name);
            rc = sp_file_read_all(path, &data, &len, err);
            const char *ext = strrchr(files[k].name, '.');
            sp_pathf(files[k].name, sizeof files[k].name, "%s%s", id, ext);
            if (!rc) rc = tarw_add(c->tar, files[k].name, data, len, err);
            free(data);
            remove(path);
        }
        sp_pathf(files[nf].name, sizeof files[nf].name, "%s.json", id);
        files[nf].crc = (uint32_t)crc32(crc32(0L, Z_NULL, 0), (const Bytef *)w.buf, (uInt)w.len);
        if (!rc) rc = tarw_add(c->tar, files[nf].name, w.buf, w.len, err);
        nf++;
    }
    jw_free(&w);
    *nfiles = nf;
    return rc;
}

/* Removes temporary files ("*.tmp.<pid>", staging files) left by runs that were killed, but
 * never those of a process that is still running (another shard in the same directory). */
static void remove_stale_temps(const char *dir)
{
    static const char *const subs[] = {"", "images", "annotations", "masks", "records", "shards"};
    for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++) {
        char d[4096];
        sp_pathf(d, sizeof d, "%s/%s", dir, subs[i]);
        DIR *dh = opendir(d);
        if (!dh) continue;
        struct dirent *e;
        while ((e = readdir(dh))) {
            const char *t = strstr(e->d_name, ".tmp.");
            if (!t) continue;
            long pid = strtol(t + 5, NULL, 10);
            if (pid <= 0 || (kill((pid_t)pid, 0) == 0 || errno == EPERM)) continue;
            char f[8192];
            sp_pathf(f, sizeof f, "%s/%s", d, e->d_name);
            remove(f);
        }
        closedir(dh);
    }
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
    int wds = !strcmp(rcp_string(r, "dataset.layout"), "webdataset");
    int64_t per = wds ? rcp_int(r, "dataset.shard_size") : 1;
    if (o->only >= n)
        return sp_err_set(err, "--only %lld: outside 0..%lld (-n %lld)", (long long)o->only,
                          (long long)(n - 1), (long long)n);
    if (o->only >= 0 && wds)
        return sp_err_set(err, "--only rebuilds one sample as plain files: use it with "
                          "--set dataset.layout=files");

    if (ds_find_model(o->model_path, model_path, sizeof model_path, err)) return -1;
    hm_model *m = NULL;
    if (hm_model_load(model_path, &m, err)) return -1;

    char sub[4096];
    int masks = rcp_bool(r, "outputs.masks");
    const char *subs[] = {"", "/records", wds ? "/shards" : "/images", "/annotations", "/masks"};
    int nsubs = wds ? 3 : (masks ? 5 : 4);
    for (int i = 0; i < nsubs; i++) {
        sp_pathf(sub, sizeof sub, "%s%s", dir, subs[i]);
        if (sp_mkdirs(sub, err)) { hm_model_free(m); return -1; }
    }
    if (write_lock(r, dir, seed, model_path, err) || write_labels(dir, err)) {
        hm_model_free(m);
        return -1;
    }
    remove_stale_temps(dir);

    run_ctx c = {r, dir, NULL, NULL, NULL, masks, NULL, ""};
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

    /* Units of work: single samples (files) or whole shards (webdataset); --shard K/N takes
     * the units u with u % N == K. */
    int64_t nunits = (n + per - 1) / per;
    int64_t todo = 0;
    for (int64_t u = 0; u < nunits; u++)
        if (u % sn == sk && (o->only < 0 || u == o->only))
            todo += (u + 1) * per <= n ? per : n - u * per;
    progress pr;
    progress_start(&pr, "sphear-gen", todo);
    rec_file (*files)[4] = calloc((size_t)per, sizeof *files);
    int *nfiles = calloc((size_t)per, sizeof *nfiles);
    if (!files || !nfiles) rc = sp_err_set(err, "out of memory");
    for (int64_t u = 0; u < nunits && rc == 0; u++) {
        if (u % sn != sk || (o->only >= 0 && u != o->only)) continue;
        int64_t i0 = u * per, i1 = i0 + per < n ? i0 + per : n;
        int done = o->only < 0;
        verified vc = {"", ""};
        for (int64_t i = i0; i < i1 && done; i++) done = sample_done(dir, (uint64_t)i, &vc);
        if (done) {
            for (int64_t i = i0; i < i1; i++) progress_step(&pr, 1);
            continue;
        }
        if (wds) {
            sp_pathf(c.tar_name, sizeof c.tar_name, "shards/shard-%06lld.tar", (long long)u);
            sp_pathf(sub, sizeof sub, "%s/%s", dir, c.tar_name);
            c.tar = tarw_open(sub, err);
            if (!c.tar) { rc = -1; break; }
        }
        for (int64_t i = i0; i < i1 && rc == 0; i++) {
            if (smp_draw(&s, seed, (uint64_t)i, err) ||
                make_sample(&c, &s, files[i - i0], &nfiles[i - i0], err)) {
                sp_err_prefix(err, "sample %lld", (long long)i);
                rc = -1;
                break;
            }
            if (!wds) rc = write_record(dir, &s, files[0], nfiles[0], NULL, 0, err);
            progress_step(&pr, 0);
        }
        if (wds) {
            if (rc) {
                tarw_abort(c.tar);
            } else {
                rec_file shard;
                sp_pathf(shard.name, sizeof shard.name, "%s", c.tar_name);
                rc = tarw_close(c.tar, err);
                if (!rc) rc = wr_file_crc(sub, &shard.crc, err);
                /* the shard's records, after the shard itself is in place */
                for (int64_t i = i0; i < i1 && rc == 0; i++) {
                    s.index = (uint64_t)i;
                    s.seed = sp_hash2(seed, (uint64_t)i);
                    rc = write_record(dir, &s, &shard, 1, files[i - i0], nfiles[i - i0], err);
                }
            }
            c.tar = NULL;
        }
    }
    free(files);
    free(nfiles);
    progress_finish(&pr);
    if (rc == 0) {
        int64_t missing = 0;
        rc = write_manifest(dir, n, &missing, err);
        if (rc == 0 && missing > 0 && sn > 1)
            fprintf(stderr, "sphear-gen: manifest lists %lld of %lld samples; the other shards "
                    "complete it\n", (long long)(n - missing), (long long)n);
        if (rc == 0 && !wds && rcp_bool(r, "outputs.coco")) rc = write_coco(dir, n, err);
    }
    smp_free(&s);
    pl_free(c.pl);
    free(c.rgb8);
    hm_model_free(m);
    return rc;
}
