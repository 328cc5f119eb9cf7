/* dataset: the run loop, resume, shards, manifest, lock file and exports; see dataset.h.
 *
 * The loop is sequential over samples; parallelism is inside the render (tiles over the
 * device's thread pool), so the bytes never depend on the thread count and memory stays one
 * sample's worth. A sample's files are written in the order image, masks, annotation, record:
 * the record is the commit point. */
#include "dataset.h"

#include <cJSON.h>
#include <time.h>
#include <dirent.h>
#include <signal.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#include "cluster.h"
#include "hm.h"
#include "img.h"
#include "jw.h"
#include "lmk.h"
#include "pipeline.h"
#include "pipeline_inputs.h"
#include "progress.h"
#include "records.h"
#include "sample.h"
#include "sp_file.h"
#include "sp_labels.h"
#include "sp_paths.h"
#include "tarw.h"
#include "viewer.h"
#include "write.h"

int ds_find_model(const char *explicit_path, char *out, size_t n, sp_err *err)
{
    const char *source = NULL;
    if (sp_model_path(explicit_path, out, n, &source, err)) return -1;
    if (!strcmp(source, "default")) {
        if (!sp_path_exists(out))
            return sp_err_input(err, "%s: model file not found: run 'bash tools/setup.sh' or "
                                "'sphear-gen model build -o %s', or give --model / $SPHEAR_MODEL", out, out);
        return 0;
    }
    if (!sp_path_exists(out))
        return sp_err_input(err, "%s: model file not found (%s; build it with 'sphear-gen model build -o %s')",
                            out, source, out);
    if (!sp_path_exists_file(out)) return sp_err_input(err, "%s: model file is a folder (%s)", out, source);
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

/* The lock's text: everything that defines the samples (engine, model, seed, resolved recipe).
 * Its CRC-32 is the run's recipe hash, written into every record, so a sample made by another
 * recipe, seed or model is recognised even when the lock file is gone. */
static int lock_text(const rcp_recipe *r, uint64_t seed, const char *model_path, char **text,
                     size_t *len, sp_err *err)
{
    char crc[9];
    if (file_crc_hex(model_path, crc, err)) return -1;
    *text = NULL;
    *len = 0;
    FILE *f = open_memstream(text, len);
    if (!f) return sp_err_set(err, "out of memory");
    fprintf(f, "# engine_version = \"%s\"\n# model_crc32 = \"%s\"\n# run_seed = %llu\n",
            SPHEAR_VERSION, crc, (unsigned long long)seed);
    int bad = rcp_write_resolved(r, f);
    bad |= fclose(f) != 0;
    if (bad || !*text) {
        free(*text);
        *text = NULL;
        return sp_err_set(err, "out of memory");
    }
    /* What does not define the samples stays out, so the same recipe run from another path or
     * host, or with another -n, opens the same dataset: the recipe's file path and
     * dataset.count (README.md records how many samples the folder holds). */
    char *o = *text, *q = *text;
    int in_dataset = 0;
    while (*q) {
        char *eol = strchr(q, '\n');
        size_t l = eol ? (size_t)(eol - q) + 1 : strlen(q);
        if (*q == '[') in_dataset = !strncmp(q, "[dataset]", 9);
        int drop = !strncmp(q, "# source: ", 10) || (in_dataset && !strncmp(q, "count = ", 8));
        if (!drop) {
            memmove(o, q, l);
            o += l;
        }
        q += l;
    }
    *o = 0;
    *len = (size_t)(o - *text);
    return 0;
}

/* The "recipe" field of a record file, into hash (empty when absent or unreadable). */
static void record_recipe_hash(const char *dir, int64_t i, char hash[16])
{
    char path[4096], *text = NULL;
    sp_err e;
    hash[0] = 0;
    sp_pathf(path, sizeof path, "%s/records/%06lld.json", dir, (long long)i);
    if (sp_file_read_all(path, &text, NULL, &e)) return;
    cJSON *j = cJSON_Parse(text);
    free(text);
    const cJSON *h = cJSON_GetObjectItemCaseSensitive(j, "recipe");
    if (cJSON_IsString(h) && strlen(h->valuestring) < 16) snprintf(hash, 16, "%s", h->valuestring);
    cJSON_Delete(j);
}

/* Opens the dataset's lock: an existing recipe.lock.toml must hold exactly this run's text and
 * is never rewritten; a missing one is created exclusively (of two runs starting at once into
 * one folder, one creates it and the other compares against it), after checking that no record
 * already in the folder comes from another recipe. */
static int open_lock(const char *dir, const char *text, size_t len, const char *hash, sp_err *err)
{
    char path[4096];
    sp_pathf(path, sizeof path, "%s/recipe.lock.toml", dir);
    for (int attempt = 0; attempt < 2; attempt++) {
        if (sp_path_exists(path)) {
            char *old = NULL;
            size_t oldlen = 0;
            if (sp_file_read_all(path, &old, &oldlen, err)) return sp_err_mark_input(err);
            int same = oldlen == len && memcmp(old, text, len) == 0;
            free(old);
            if (!same)
                return sp_err_input(err, "%s: this folder holds a dataset of a different recipe, "
                                    "seed, engine version or model; choose another -o, or run "
                                    "with what made it", path);
            return 0;
        }
        int64_t *idx = NULL;
        size_t n = 0;
        if (rec_list(dir, &idx, &n, err)) return -1;
        for (size_t k = 0; k < n; k++) {
            char h[16];
            record_recipe_hash(dir, idx[k], h);
            if (strcmp(h, hash)) {
                long long bad = (long long)idx[k];
                free(idx);
                return sp_err_input(err, "%s/records/%06lld.json: recipe.lock.toml is missing and "
                                    "this sample was made by another recipe, seed or model "
                                    "(recipe hash '%s', this run '%s'); choose another -o",
                                    dir, bad, h, hash);
            }
        }
        free(idx);
        int rc = sp_file_create_exclusive(path, text, len, err);
        if (rc <= 0) return rc;
        /* another run created it first: compare with what it wrote */
    }
    return sp_err_set(err, "%s: cannot open the dataset lock", path);
}

/* The mirror partner of every landmark on the neutral head (lmk_mirror_partners). FaceMesh's
 * canonical mesh is symmetric (0.03 mm here), so this is a permutation and its own inverse;
 * anything else is an error. */
static int landmark_flips(const hm_model *m, int flip[HM_N_LANDMARKS], sp_err *err)
{
    hm_head *h = hm_head_new(m);
    if (!h) return sp_err_set(err, "out of memory");
    hm_params p;
    hm_params_neutral(&p);
    if (hm_eval(m, &p, h, err)) { hm_head_free(h); return -1; }
    lmk_mirror_partners(h->lm3d, flip);
    hm_head_free(h);
    for (int i = 0; i < HM_N_LANDMARKS; i++)
        if (flip[flip[i]] != i) return sp_err_set(err, "landmark %d: its mirror partner %d does not pair back", i, flip[i]);
    return 0;
}

static int write_labels(const char *dir, const rcp_recipe *r, const hm_model *m, sp_err *err)
{
    int flip[HM_N_LANDMARKS];
    if (landmark_flips(m, flip, err)) return -1;
    jw w;
    jw_init(&w);
    jw_obj_begin(&w);
    jw_key(&w, "ignore_id");
    jw_int(&w, SP_LABEL_IGNORE);
    jw_key(&w, "colours");
    jw_obj_begin(&w);
    for (int i = 0; i < SP_LABEL_COUNT; i++) {
        char k[8];
        unsigned char c[3];
        snprintf(k, sizeof k, "%d", i);
        sp_label_colour(i, c);
        jw_key(&w, k);
        jw_arr_begin(&w);
        for (int q = 0; q < 3; q++) jw_int(&w, c[q]);
        jw_arr_end(&w);
    }
    jw_obj_end(&w);
    jw_key(&w, "flip_478");
    jw_arr_begin(&w);
    for (int i = 0; i < HM_N_LANDMARKS; i++) jw_int(&w, flip[i]);
    jw_arr_end(&w);
    jw_key(&w, "flip_68");
    jw_arr_begin(&w);
    for (int k = 0; k < LMK_IBUG68_COUNT; k++) jw_int(&w, lmk_ibug68_mirror(k));
    jw_arr_end(&w);
    jw_key(&w, "flip_segmentation");
    jw_arr_begin(&w);
    for (int i = 0; i < SP_LABEL_COUNT; i++) jw_int(&w, sp_label_mirror(i));
    jw_arr_end(&w);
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
    /* the 68 points of this dataset's convention (outputs.jaw_68): (1-w) L[a] + w L[b] */
    lmk_jaw jaw = lmk_jaw_parse(rcp_string(r, "outputs.jaw_68"));
    jw_key(&w, "jaw_68");
    jw_str(&w, lmk_jaw_name(jaw));
    jw_key(&w, "ibug68_blend");
    jw_arr_begin(&w);
    for (int k = 0; k < LMK_IBUG68_COUNT; k++) {
        lmk_blend bl = lmk_ibug68_blend(jaw, k);
        jw_arr_begin(&w);
        jw_int(&w, bl.a);
        jw_int(&w, bl.b);
        jw_num(&w, bl.w, 4);
        jw_arr_end(&w);
    }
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

/* Most files one sample writes: image, masks, label PNG, annotation. */
#define DS_MAX_FILES 4

/* What a record must say for its sample to count as done in this run. */
typedef struct expect {
    const char *hash;      /* the run's recipe hash */
    uint64_t seed;         /* the run seed */
    const char *ext;       /* image extension */
    int rgb, masks, label_png, wds;
} expect;

/* 1 if sample idx is complete: its record parses, was made by this run's recipe and seed, lists
 * exactly the files this run makes for it, and every file has its CRC. 0 if it must be (re)made.
 * -1 (err filled) if the record belongs to another dataset: such a folder is not resumed. */
static int sample_done(const char *dir, uint64_t idx, const expect *x, verified *vc, sp_err *err)
{
    char path[4096];
    sp_pathf(path, sizeof path, "%s/records/%06llu.json", dir, (unsigned long long)idx);
    char *text = NULL;
    sp_err e;
    if (!sp_path_exists(path) || sp_file_read_all(path, &text, NULL, &e)) return 0;
    cJSON *j = cJSON_Parse(text);
    free(text);
    if (!j) return 0;
    char id[32], seed[32];
    snprintf(id, sizeof id, "%06llu", (unsigned long long)idx);
    snprintf(seed, sizeof seed, "0x%016llx", (unsigned long long)sp_hash2(x->seed, idx));
    const cJSON *jh = cJSON_GetObjectItemCaseSensitive(j, "recipe");
    const cJSON *js = cJSON_GetObjectItemCaseSensitive(j, "seed");
    const cJSON *ji = cJSON_GetObjectItemCaseSensitive(j, "index");
    if (!cJSON_IsString(jh) || !cJSON_IsString(js) || !cJSON_IsNumber(ji)) {
        cJSON_Delete(j);
        return 0; /* damaged, or from before records carried these: make it again */
    }
    if (strcmp(jh->valuestring, x->hash) || strcmp(js->valuestring, seed) ||
        ji->valuedouble != (double)idx) {
        sp_err_input(err, "%s: this sample was made by another recipe or seed (recipe hash '%s', "
                     "seed %s; this run expects '%s', %s); choose another -o", path,
                     jh->valuestring, js->valuestring, x->hash, seed);
        cJSON_Delete(j);
        return -1;
    }
    /* the files this run writes for the sample */
    char want[DS_MAX_FILES][64];
    int nwant = 0;
    if (x->wds) {
        if (x->rgb) snprintf(want[nwant++], 64, "%s.%s", id, x->ext);
        if (x->masks) snprintf(want[nwant++], 64, "%s.masks.exr", id);
        if (x->label_png) snprintf(want[nwant++], 64, "%s.label.png", id);
        snprintf(want[nwant++], 64, "%s.json", id);
    } else {
        if (x->rgb) snprintf(want[nwant++], 64, "images/%s.%s", id, x->ext);
        if (x->masks) snprintf(want[nwant++], 64, "masks/%s.exr", id);
        if (x->label_png) snprintf(want[nwant++], 64, "labels/%s.png", id);
        snprintf(want[nwant++], 64, "annotations/%s.json", id);
    }
    const cJSON *crcs = cJSON_GetObjectItemCaseSensitive(j, "crc32");
    const cJSON *mem = cJSON_GetObjectItemCaseSensitive(j, x->wds ? "members" : "crc32");
    int ok = cJSON_IsObject(crcs) && cJSON_IsObject(mem) && cJSON_GetArraySize(mem) == nwant;
    for (int k = 0; k < nwant && ok; k++) {
        const cJSON *c = cJSON_GetObjectItemCaseSensitive(mem, want[k]);
        ok = cJSON_IsString(c) && strlen(c->valuestring) == 8;
    }
    if (x->wds && ok) ok = cJSON_GetArraySize(crcs) == 1;
    const cJSON *it;
    cJSON_ArrayForEach(it, crcs) {
        if (!ok) break;
        char fp[4096], hex[9];
        if (!cJSON_IsString(it) || strstr(it->string, "..") || it->string[0] == '/') { ok = 0; break; }
        sp_pathf(fp, sizeof fp, "%s/%s", dir, it->string);
        if (!strcmp(vc->path, fp)) {
            memcpy(hex, vc->crc, sizeof hex);
        } else {
            if (!sp_path_exists(fp) || file_crc_hex(fp, hex, &e)) { ok = 0; break; }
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
static int write_record(const char *dir, const char *hash, const smp_sample *s,
                        const char *summary, const rec_file *files, int nfiles,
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
    jw_key(&w, "recipe");
    jw_str(&w, hash);
    if (summary) {
        jw_key(&w, "summary");
        jw_raw(&w, summary);
    }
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

/* ---- the dataset's own files ---------------------------------------------------------- */

/* Counts of one categorical or binned quantity, for the dataset card. */
#define HIST_MAX 48
typedef struct hist {
    const char *title;
    int nbins;
    char name[HIST_MAX][48];
    int64_t count[HIST_MAX];
} hist;

static void hist_add(hist *h, const char *name)
{
    int i = 0;
    while (i < h->nbins && strcmp(h->name[i], name)) i++;
    if (i == h->nbins) {
        if (h->nbins == HIST_MAX) {
            i = HIST_MAX - 1;
            snprintf(h->name[i], sizeof h->name[i], "(other)");
        } else {
            snprintf(h->name[h->nbins++], sizeof h->name[0], "%.47s", name);
        }
    }
    h->count[i]++;
}

static void hist_add_binned(hist *h, double v, double lo, double hi, double step)
{
    if (v < lo) v = lo;
    if (v >= hi) v = hi - step / 2;
    double b = lo + step * (double)(int)((v - lo) / step);
    char name[48];
    snprintf(name, sizeof name, "%+4.0f .. %+4.0f", b, b + step);
    hist_add(h, name);
}

static int cmp_bin(const void *a, const void *b) { return strcmp(a, b); }

static void hist_print(FILE *f, hist *h, int sorted_names)
{
    if (sorted_names) { /* bins of numbers print in order: their names sort as numbers do */
        for (int i = 1; i < h->nbins; i++)
            for (int j = i; j > 0; j--) {
                double a = strtod(h->name[j - 1], NULL), b = strtod(h->name[j], NULL);
                if (a <= b) break;
                char t[48];
                int64_t c = h->count[j];
                memcpy(t, h->name[j], sizeof t);
                memcpy(h->name[j], h->name[j - 1], sizeof t);
                memcpy(h->name[j - 1], t, sizeof t);
                h->count[j] = h->count[j - 1];
                h->count[j - 1] = c;
            }
    } else {
        (void)cmp_bin;
    }
    int64_t max = 1, tot = 0;
    for (int i = 0; i < h->nbins; i++) {
        if (h->count[i] > max) max = h->count[i];
        tot += h->count[i];
    }
    fprintf(f, "%s (%lld samples):\n\n```\n", h->title, (long long)tot);
    for (int i = 0; i < h->nbins; i++) {
        int bar = (int)(40 * h->count[i] / max);
        fprintf(f, "%-22s %7lld  ", h->name[i], (long long)h->count[i]);
        for (int k = 0; k < bar; k++) fputc('#', f);
        fputc('\n', f);
    }
    fprintf(f, "```\n\n");
}

/* The split of a sample, drawn from its seed alone (so shards and resumes agree); with an
 * identity pool (head.identity_pool = P > 0) from its identity's seed, so every identity is in
 * exactly one split (smp_identity_seed: sample i shows identity i % P). */
static const char *split_of(uint64_t sample_seed, double val, double test)
{
    double u = (double)(sp_hash2(sample_seed, 0x73706c6974ull) >> 11) * 0x1.0p-53;
    return u < val ? "val" : u < val + test ? "test" : "train";
}

/* Webdataset layout without an identity pool: the split is drawn per shard (from the run seed
 * and the shard's number), so every shard holds one split and a loader reads only its split's
 * shards (shards-train.txt ...); the fractions then hold over shards, not samples. With a pool,
 * the identity decides (as for the files layout) and shards mix splits. */
static const char *split_of_sample(uint64_t run_seed, int64_t pool, int64_t index,
                                   uint64_t sample_seed, int64_t shard_size, double val, double test)
{
    if (pool > 0) return split_of(smp_identity_seed(run_seed, (uint64_t)(index % pool)), val, test);
    if (shard_size > 0) return split_of(sp_hash2(run_seed ^ 0x7368617264ull, (uint64_t)(index / shard_size)), val, test);
    return split_of(sample_seed, val, test);
}

static void write_card(FILE *f, const rcp_recipe *r, const char *dir, int wds, int64_t count,
                       int64_t n_split[3], int64_t n_shards[3], hist *hs, int nh)
{
    fprintf(f, "# %s\n\n", rcp_string(r, "dataset.name"));
    fprintf(f, "A synthetic face dataset made by sphear-gen %s from the recipe `%s` (resolved in "
            "`recipe.lock.toml`). This folder holds **%lld samples** (layout `%s`) at %lldx%lld "
            "pixels, %lld samples per pixel. This card is rewritten at the end of every run.\n\n",
            SPHEAR_VERSION, rcp_path(r), (long long)count, wds ? "webdataset" : "files",
            (long long)rcp_int(r, "image.width"), (long long)rcp_int(r, "image.height"),
            (long long)rcp_int(r, "image.spp"));
    fprintf(f, "## Files\n\n");
    if (wds)
        fprintf(f, "- `shards/shard-NNNNNN.tar`: %lld samples each, members `NNNNNN.png` (image), "
                "`NNNNNN.json` (annotation)%s%s\n", (long long)rcp_int(r, "dataset.shard_size"),
                rcp_bool(r, "outputs.masks") ? ", `NNNNNN.exr` (masks)" : "",
                rcp_bool(r, "outputs.label_png") ? ", `NNNNNN.label.png` (segmentation ids)" : "");
    else
        fprintf(f, "- `images/`: RGB images; `annotations/`: labels per sample (JSON)%s%s\n"
                "- `metadata.jsonl`: one line per image with its `file_name` (Hugging Face "
                "`datasets` ImageFolder reads it)\n",
                rcp_bool(r, "outputs.masks") ? "; `masks/`: EXR (template XYZ, segmentation id, "
                "depth Z, normals, alpha)" : "",
                rcp_bool(r, "outputs.label_png") ? "; `labels/`: segmentation ids as 8-bit PNG" : "");
    fprintf(f, "- `records/`, `manifest.jsonl`: every sample's files and CRC-32s\n"
            "- `labels.json`: segmentation ids, names and colours, landmark groups, visibility "
            "codes, flip permutations (`flip_478`, `flip_68`, `flip_segmentation`)\n"
            "- `splits/train.txt`, `val.txt`, `test.txt`: %lld / %lld / %lld sample ids\n%s",
            (long long)n_split[0], (long long)n_split[1], (long long)n_split[2],
            rcp_bool(r, "outputs.coco") ? "- `coco_keypoints.json`: COCO keypoints (478 points)\n" : "");
    int64_t pool = rcp_int(r, "head.identity_pool");
    if (wds)
        fprintf(f, "- `shards-train.txt`, `shards-val.txt`, `shards-test.txt`: the shards that hold each split "
                "(%lld / %lld / %lld shards)%s\n", (long long)n_shards[0], (long long)n_shards[1],
                (long long)n_shards[2], pool > 0 ? "; with an identity pool a shard can hold "
                "samples of several splits, so filter by `splits/`" : "; every shard holds one split");
    fprintf(f, "\n## Identities and splits\n\n");
    if (pool > 0)
        fprintf(f, "An identity pool of **%lld identities**: sample i shows identity i %% %lld "
                "(shape and appearance from the identity; expression, pose, hair, light and camera "
                "drawn per sample), so each identity appears in about %.1f samples. Splits are drawn "
                "per identity: every identity is in exactly one of train, val and test (fractions "
                "%.3g / %.3g / %.3g of identities).\n\n", (long long)pool, (long long)pool,
                (double)count / (double)pool, 1.0 - rcp_float(r, "dataset.split_val") - rcp_float(r, "dataset.split_test"),
                rcp_float(r, "dataset.split_val"), rcp_float(r, "dataset.split_test"));
    else
        fprintf(f, "Every sample is a new identity (no identity pool, `head.identity_pool = 0`). "
                "Splits are drawn per %s (fractions %.3g / %.3g / %.3g).\n\n", wds ? "shard" : "sample",
                1.0 - rcp_float(r, "dataset.split_val") - rcp_float(r, "dataset.split_test"),
                rcp_float(r, "dataset.split_val"), rcp_float(r, "dataset.split_test"));
    fprintf(f, "Every field is described in sphear-gen's `docs/dataset.md`.\n\n");
    fprintf(f, "## What was drawn\n\nHead pose relative to the camera (degrees; yaw > 0 turns the "
            "face towards image right), and the sampled categories:\n\n");
    for (int i = 0; i < nh; i++) hist_print(f, &hs[i], i < 2);
    fprintf(f, "## Labels\n\nSegmentation ids (masks `label` channel, `labels/` PNGs; %d is "
            "reserved as an ignore id and never written):\n\n| id | name |\n|---|---|\n",
            SP_LABEL_IGNORE);
    for (int i = 0; i < SP_LABEL_COUNT; i++) fprintf(f, "| %d | %s |\n", i, sp_label_name(i));
    fprintf(f, "\nLandmark visibility: 0 visible, 1 hidden by the head itself, 2 hidden by hair, "
            "3 outside the image or behind the camera. Landmarks are MediaPipe FaceMesh's 478 "
            "(468 face + 10 iris), in pixels with pixel centres at +0.5.\n\n");
    fprintf(f, "## How to load\n\n```python\nimport sphear_data                      # pip install "
            "./python from the sphear-gen checkout\nds = sphear_data.open(\"%s\", split=\"train\")\n"
            "s = ds[0]                               # dict: image, landmarks_2d, visibility, label, ...\n"
            "```\n\n", dir);
    fprintf(f, "## Licences and attributions\n\n"
            "- Made with sphear-gen (Apache License 2.0).\n"
            "- The head model derives from ICT-FaceKit Light, MIT License, Copyright (c) 2020 USC "
            "Institute for Creative Technologies (the full notice travels in the model file's "
            "metadata, `ict_license`).\n"
            "- The landmark definition derives from the MediaPipe FaceMesh canonical geometry, "
            "Apache License 2.0, Copyright Google LLC (npm `@mediapipe/face_mesh`).\n"
            "- Environment maps: each sample's file is named in its annotation (`lighting.hdri`). "
            "Blender's bundled studio worlds come from Poly Haven (CC0); any other map carries "
            "its own licence, which applies to images lit by it.\n");
}

/* manifest.jsonl, splits/, metadata.jsonl (files layout) and README.md (the dataset card),
 * all from the records: they hold nothing the records do not, so they are rebuilt whole at
 * the end of every run (never appended to) and a lost or damaged one is repaired by running
 * again. *count receives the records listed. */
static int write_dataset_files(const rcp_recipe *r, const char *dir, uint64_t run_seed, int wds,
                               const char *ext, int64_t *count, sp_err *err)
{
    int64_t pool = rcp_int(r, "head.identity_pool");
    int64_t *idx = NULL;
    size_t n = 0;
    if (rec_list(dir, &idx, &n, err)) return -1;
    char *man = NULL, *sp[3] = {NULL, NULL, NULL}, *meta = NULL;
    size_t manlen = 0, splen[3] = {0, 0, 0}, metalen = 0;
    FILE *fm = open_memstream(&man, &manlen), *fmeta = open_memstream(&meta, &metalen);
    FILE *fs[3] = {open_memstream(&sp[0], &splen[0]), open_memstream(&sp[1], &splen[1]),
                   open_memstream(&sp[2], &splen[2])};
    static const char *const split_names[3] = {"train", "val", "test"};
    int64_t n_split[3] = {0, 0, 0};
    /* webdataset: shards-train.txt, shards-val.txt, shards-test.txt list the shards of each split */
    int64_t shard_size = wds ? rcp_int(r, "dataset.shard_size") : 0, last_shard[3] = {-1, -1, -1};
    int64_t n_shards[3] = {0, 0, 0};
    char *shl[3] = {NULL, NULL, NULL};
    size_t shlen[3] = {0, 0, 0};
    FILE *fsh[3] = {NULL, NULL, NULL};
    for (int q = 0; q < 3 && wds; q++) fsh[q] = open_memstream(&shl[q], &shlen[q]);
    hist hs[7];
    memset(hs, 0, sizeof hs);
    hs[0].title = "Head yaw";
    hs[1].title = "Head pitch";
    hs[2].title = "Fitzpatrick skin type";
    hs[3].title = "Hairstyle";
    hs[4].title = "Expression";
    hs[5].title = "HDRI";
    hs[6].title = "Light source";
    double val = rcp_float(r, "dataset.split_val"), test = rcp_float(r, "dataset.split_test");
    *count = 0;
    int rc = 0;
    if (!fm || !fmeta || !fs[0] || !fs[1] || !fs[2] || (wds && (!fsh[0] || !fsh[1] || !fsh[2])))
        rc = sp_err_set(err, "out of memory");
    for (size_t k = 0; k < n && !rc; k++) {
        char path[4096], *rec = NULL;
        size_t rl = 0;
        sp_err e;
        sp_pathf(path, sizeof path, "%s/records/%06lld.json", dir, (long long)idx[k]);
        if (sp_file_read_all(path, &rec, &rl, &e)) continue;
        cJSON *j = cJSON_Parse(rec);
        const cJSON *seed = cJSON_GetObjectItemCaseSensitive(j, "seed");
        if (!cJSON_IsString(seed)) { /* damaged: the next run makes the sample again */
            cJSON_Delete(j);
            free(rec);
            continue;
        }
        fwrite(rec, 1, rl, fm);
        free(rec);
        (*count)++;
        int si = 0;
        const char *sn = split_of_sample(run_seed, pool, idx[k], strtoull(seed->valuestring, NULL, 16),
                                         shard_size, val, test);
        while (strcmp(split_names[si], sn)) si++;
        fprintf(fs[si], "%06lld\n", (long long)idx[k]);
        n_split[si]++;
        if (wds) { /* the shard's name in its split's list, once (records come in index order) */
            int64_t sh = idx[k] / shard_size;
            if (last_shard[si] != sh) {
                fprintf(fsh[si], "shards/shard-%06lld.tar\n", (long long)sh);
                last_shard[si] = sh;
                n_shards[si]++;
            }
        }
        if (!wds && rcp_bool(r, "outputs.rgb")) /* no images: no image metadata */
            fprintf(fmeta, "{\"file_name\": \"images/%06lld.%s\", \"id\": \"%06lld\", \"annotation\": "
                    "\"annotations/%06lld.json\", \"split\": \"%s\"}\n", (long long)idx[k], ext,
                    (long long)idx[k], (long long)idx[k], sn);
        const cJSON *sm = cJSON_GetObjectItemCaseSensitive(j, "summary");
        if (cJSON_IsObject(sm)) {
            const cJSON *v;
            if (cJSON_IsNumber(v = cJSON_GetObjectItemCaseSensitive(sm, "yaw_deg"))) hist_add_binned(&hs[0], v->valuedouble, -90, 90, 15);
            if (cJSON_IsNumber(v = cJSON_GetObjectItemCaseSensitive(sm, "pitch_deg"))) hist_add_binned(&hs[1], v->valuedouble, -60, 60, 10);
            static const char *const keys[5] = {"fitzpatrick", "hair_style", "expression", "hdri",
                                                "light_source"};
            for (int q = 0; q < 5; q++)
                if (cJSON_IsString(v = cJSON_GetObjectItemCaseSensitive(sm, keys[q])) &&
                    (q != 3 || v->valuestring[0])) /* sky and studio samples have no HDRI */
                    hist_add(&hs[2 + q], v->valuestring);
        }
        cJSON_Delete(j);
    }
    free(idx);
    int bad = 0;
    if (fm) bad |= fclose(fm) != 0;
    if (fmeta) bad |= fclose(fmeta) != 0;
    for (int q = 0; q < 3; q++) {
        if (fs[q]) bad |= fclose(fs[q]) != 0;
        if (fsh[q]) bad |= fclose(fsh[q]) != 0;
    }
    if (!rc && bad) rc = sp_err_set(err, "out of memory");
    char path[4096];
    if (!rc) {
        sp_pathf(path, sizeof path, "%s/manifest.jsonl", dir);
        rc = sp_file_write_atomic(path, man ? man : "", manlen, err);
    }
    if (!rc) {
        sp_pathf(path, sizeof path, "%s/splits", dir);
        rc = sp_mkdirs(path, err);
    }
    for (int q = 0; q < 3 && !rc; q++) {
        sp_pathf(path, sizeof path, "%s/splits/%s.txt", dir, split_names[q]);
        rc = sp_file_write_atomic(path, sp[q] ? sp[q] : "", splen[q], err);
    }
    for (int q = 0; q < 3 && !rc && wds; q++) {
        sp_pathf(path, sizeof path, "%s/shards-%s.txt", dir, split_names[q]);
        rc = sp_file_write_atomic(path, shl[q] ? shl[q] : "", shlen[q], err);
    }
    if (!rc && !wds) {
        sp_pathf(path, sizeof path, "%s/metadata.jsonl", dir);
        rc = sp_file_write_atomic(path, meta ? meta : "", metalen, err);
    }
    if (!rc) {
        char *card = NULL;
        size_t cardlen = 0;
        FILE *fc = open_memstream(&card, &cardlen);
        if (!fc) {
            rc = sp_err_set(err, "out of memory");
        } else {
            write_card(fc, r, dir, wds, *count, n_split, n_shards, hs, 7);
            rc = fclose(fc) != 0 ? sp_err_set(err, "out of memory") : 0;
            sp_pathf(path, sizeof path, "%s/README.md", dir);
            if (!rc) rc = sp_file_write_atomic(path, card, cardlen, err);
        }
        free(card);
    }
    free(man);
    free(meta);
    for (int q = 0; q < 3; q++) {
        free(sp[q]);
        free(shl[q]);
    }
    if (rc) sp_err_prefix(err, "dataset files not written (every sample is kept in records/; the "
                          "next run rebuilds manifest.jsonl, splits/ and README.md from them)");
    return rc;
}

/* ---- dataset-level exports ------------------------------------------------------------ */

/* Calls fn(user, index, json text, where) for every sample's annotation: files layout from
 * annotations/ for each record, webdataset from the .json members of every shard. */
typedef int (*ann_fn)(void *user, int64_t index, const char *text, size_t len, const char *where,
                      sp_err *err);

typedef struct tar_ann {
    ann_fn fn;
    void *user;
    const char *tar;
} tar_ann;

static int tar_member(void *user, const char *name, const void *data, size_t len, sp_err *err)
{
    tar_ann *t = user;
    size_t n = strlen(name);
    if (n < 6 || strcmp(name + n - 5, ".json")) return 0;
    char base[128];
    snprintf(base, sizeof base, "%.*s.json", (int)(n - 5 < 100 ? n - 5 : 100), name);
    int64_t idx = rec_index(base);
    if (idx < 0) return 0;
    char *text = malloc(len + 1);
    if (!text) return sp_err_set(err, "out of memory");
    memcpy(text, data, len);
    text[len] = 0;
    char where[4200];
    snprintf(where, sizeof where, "%s:%s", t->tar, name);
    int rc = t->fn(t->user, idx, text, len, where, err);
    free(text);
    return rc;
}

static int each_annotation(const char *dir, int wds, ann_fn fn, void *user, sp_err *err)
{
    if (wds) {
        char d[4096];
        sp_pathf(d, sizeof d, "%s/shards", dir);
        DIR *dh = opendir(d);
        if (!dh) return 0;
        /* shard names in order, so exports list samples by index */
        char **names = NULL;
        size_t n = 0, cap = 0;
        struct dirent *e;
        int rc = 0;
        while ((e = readdir(dh)) && !rc) {
            size_t l = strlen(e->d_name);
            if (strncmp(e->d_name, "shard-", 6) || l < 5 || strcmp(e->d_name + l - 4, ".tar")) continue;
            if (n == cap) {
                cap = cap ? 2 * cap : 64;
                char **nn = realloc(names, cap * sizeof *nn);
                if (!nn) { rc = sp_err_set(err, "out of memory"); break; }
                names = nn;
            }
            if (!(names[n] = strdup(e->d_name))) rc = sp_err_set(err, "out of memory");
            else n++;
        }
        closedir(dh);
        for (size_t i = 1; i < n; i++) /* insertion sort: a few hundred shards */
            for (size_t j = i; j > 0 && strcmp(names[j - 1], names[j]) > 0; j--) {
                char *t = names[j];
                names[j] = names[j - 1];
                names[j - 1] = t;
            }
        for (size_t i = 0; i < n && !rc; i++) {
            char tp[8192];
            sp_pathf(tp, sizeof tp, "%s/%s", d, names[i]);
            tar_ann t = {fn, user, tp};
            rc = tarw_read_each(tp, tar_member, &t, err);
        }
        for (size_t i = 0; i < n; i++) free(names[i]);
        free(names);
        return rc;
    }
    int64_t *idx = NULL;
    size_t n = 0;
    if (rec_list(dir, &idx, &n, err)) return -1;
    int rc = 0;
    for (size_t k = 0; k < n && !rc; k++) {
        char path[4096], *text = NULL;
        size_t len = 0;
        sp_pathf(path, sizeof path, "%s/annotations/%06lld.json", dir, (long long)idx[k]);
        if (!sp_path_exists(path)) continue;
        if (sp_file_read_all(path, &text, &len, err)) { rc = -1; break; }
        rc = fn(user, idx[k], text, len, path, err);
        free(text);
    }
    free(idx);
    return rc;
}

typedef struct coco_ctx {
    jw images, anns;
} coco_ctx;

/* One annotation into COCO's images and annotations arrays (ids from 1: pycocotools treats 0
 * as "no match"). */
static int coco_one(void *user, int64_t i, const char *text, size_t len, const char *where, sp_err *err)
{
    (void)len;
    coco_ctx *c = user;
    cJSON *j = cJSON_Parse(text);
    const cJSON *img = cJSON_GetObjectItemCaseSensitive(j, "image");
    const cJSON *wd = cJSON_GetObjectItemCaseSensitive(j, "width");
    const cJSON *ht = cJSON_GetObjectItemCaseSensitive(j, "height");
    const cJSON *lm = cJSON_GetObjectItemCaseSensitive(j, "landmarks_2d");
    const cJSON *vis = cJSON_GetObjectItemCaseSensitive(j, "visibility");
    const cJSON *box = cJSON_GetObjectItemCaseSensitive(j, "face_box");
    const cJSON *fm = cJSON_GetObjectItemCaseSensitive(j, "face_mask");
    const cJSON *fa = cJSON_GetObjectItemCaseSensitive(j, "face_mask_area");
    int ok = cJSON_IsString(img) && cJSON_IsNumber(wd) && cJSON_IsNumber(ht) &&
             cJSON_IsArray(lm) && cJSON_IsArray(vis) && cJSON_IsArray(box) &&
             cJSON_GetArraySize(lm) == HM_N_LANDMARKS && cJSON_GetArraySize(vis) == HM_N_LANDMARKS &&
             cJSON_GetArraySize(box) == 4;
    for (int k = 0; ok && k < 4; k++) ok = cJSON_IsNumber(cJSON_GetArrayItem(box, k));
    for (int k = 0; ok && k < HM_N_LANDMARKS; k++) {
        const cJSON *pt = cJSON_GetArrayItem(lm, k);
        ok = cJSON_IsNumber(cJSON_GetArrayItem(vis, k)) && cJSON_IsArray(pt) &&
             cJSON_GetArraySize(pt) >= 2 && cJSON_IsNumber(cJSON_GetArrayItem(pt, 0)) &&
             cJSON_IsNumber(cJSON_GetArrayItem(pt, 1));
    }
    const cJSON *counts = cJSON_GetObjectItemCaseSensitive(fm, "counts");
    if (ok && fm) ok = cJSON_IsArray(counts) && cJSON_IsNumber(fa);
    if (!ok) {
        cJSON_Delete(j);
        return sp_err_input(err, "%s: not a sphear-gen annotation (a field of image, width, "
                            "height, landmarks_2d, visibility, face_box or face_mask is missing "
                            "or of the wrong type); remove its record to have it made again", where);
    }
    double W = wd->valuedouble, H = ht->valuedouble;
    jw *w = &c->images;
    jw_obj_begin(w);
    jw_key(w, "id");
    jw_int(w, i + 1);
    jw_key(w, "file_name");
    jw_str(w, img->valuestring);
    jw_key(w, "width");
    jw_int(w, (int64_t)W);
    jw_key(w, "height");
    jw_int(w, (int64_t)H);
    jw_obj_end(w);
    w = &c->anns;
    jw_obj_begin(w);
    jw_key(w, "id");
    jw_int(w, i + 1);
    jw_key(w, "image_id");
    jw_int(w, i + 1);
    jw_key(w, "category_id");
    jw_int(w, 1);
    jw_key(w, "iscrowd");
    jw_int(w, 0);
    float b[4];
    for (int k = 0; k < 4; k++) {
        double v = cJSON_GetArrayItem(box, k)->valuedouble, lim = k % 2 ? H : W;
        b[k] = (float)(v < 0 ? 0 : v > lim ? lim : v); /* clipped to the image */
    }
    float bb[4] = {b[0], b[1], b[2] - b[0] > 0 ? b[2] - b[0] : 0, b[3] - b[1] > 0 ? b[3] - b[1] : 0};
    jw_key(w, "bbox");
    jw_num_array(w, bb, 4, 3);
    if (fm) {
        jw_key(w, "segmentation");
        jw_obj_begin(w);
        jw_key(w, "size");
        jw_arr_begin(w);
        jw_int(w, (int64_t)H);
        jw_int(w, (int64_t)W);
        jw_arr_end(w);
        jw_key(w, "counts");
        jw_arr_begin(w);
        const cJSON *it;
        cJSON_ArrayForEach(it, counts) jw_int(w, (int64_t)it->valuedouble);
        jw_arr_end(w);
        jw_obj_end(w);
        jw_key(w, "area");
        jw_int(w, (int64_t)fa->valuedouble);
    } else {
        jw_key(w, "area");
        jw_num(w, bb[2] * bb[3], 3);
    }
    jw_key(w, "keypoints");
    jw_arr_begin(w);
    int nvis = 0;
    for (int k = 0; k < HM_N_LANDMARKS; k++) {
        const cJSON *pt = cJSON_GetArrayItem(lm, k);
        int v = (int)cJSON_GetArrayItem(vis, k)->valuedouble;
        int cv = v == 0 ? 2 : v == 3 ? 0 : 1;
        nvis += cv > 0;
        /* the spec: an unlabelled point (v = 0) has x = y = 0 */
        jw_num(w, cv ? cJSON_GetArrayItem(pt, 0)->valuedouble : 0, 3);
        jw_num(w, cv ? cJSON_GetArrayItem(pt, 1)->valuedouble : 0, 3);
        jw_int(w, cv);
    }
    jw_arr_end(w);
    jw_key(w, "num_keypoints");
    jw_int(w, nvis);
    jw_obj_end(w);
    cJSON_Delete(j);
    return 0;
}

/* coco_keypoints.json: FaceMesh's 478 points as one "face" category (v = 2 visible, 1 labelled
 * but occluded, 0 outside the image), the skeleton from the landmark contours, the face region
 * as RLE segmentation; for both layouts. */
static int write_coco(const char *dir, int wds, sp_err *err)
{
    jw w;
    jw_init(&w);
    jw_obj_begin(&w);
    jw_key(&w, "info");
    jw_obj_begin(&w);
    jw_key(&w, "description");
    jw_str(&w, "sphear-gen synthetic faces, 478 MediaPipe FaceMesh keypoints");
    jw_key(&w, "version");
    jw_str(&w, SPHEAR_VERSION);
    jw_obj_end(&w);
    jw_key(&w, "licenses");
    jw_arr_begin(&w);
    jw_arr_end(&w);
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
    jw_key(&w, "skeleton"); /* 1-based keypoint pairs along every landmark contour */
    jw_arr_begin(&w);
    for (const lmk_group *g = lmk_groups(); g->name; g++)
        for (int k = 0; k + 1 < g->count + (g->closed && g->count > 2); k++) {
            jw_arr_begin(&w);
            jw_int(&w, g->index[k] + 1);
            jw_int(&w, g->index[(k + 1) % g->count] + 1);
            jw_arr_end(&w);
        }
    jw_arr_end(&w);
    jw_obj_end(&w);
    jw_arr_end(&w);
    coco_ctx c;
    jw_init(&c.images);
    jw_init(&c.anns);
    jw_arr_begin(&c.images);
    jw_arr_begin(&c.anns);
    int rc = each_annotation(dir, wds, coco_one, &c, err);
    jw_arr_end(&c.images);
    jw_arr_end(&c.anns);
    if (!rc && (!jw_ok(&c.images) || !jw_ok(&c.anns))) rc = sp_err_set(err, "out of memory");
    if (!rc) {
        jw_key(&w, "images");
        jw_raw(&w, c.images.buf);
        jw_key(&w, "annotations");
        jw_raw(&w, c.anns.buf);
        jw_obj_end(&w);
        jw_newline(&w);
        char path[4096];
        sp_pathf(path, sizeof path, "%s/coco_keypoints.json", dir);
        rc = jw_ok(&w) ? sp_file_write_atomic(path, w.buf, w.len, err) : sp_err_set(err, "out of memory");
    }
    jw_free(&w);
    jw_free(&c.images);
    jw_free(&c.anns);
    return rc;
}

/* ---- one sample ------------------------------------------------------------------------ */

typedef struct run_ctx {
    const rcp_recipe *r;
    const char *dir;
    pl_pipeline *pl;
    uint8_t *rgb8;
    const char *ext;
    int masks, label_png;
    uint8_t *lab8;          /* label_png: the 8-bit label plane */
    tarw *tar;              /* webdataset: the shard being written */
    char tar_name[64];      /* "shards/shard-000000.tar" */
} run_ctx;

/* One encoded output: its bytes go to a file (layout files) or a shard member. */
static int put(run_ctx *c, const char *name, const void *data, size_t len, rec_file *f, sp_err *err)
{
    char path[4096];
    snprintf(f->name, sizeof f->name, "%s", name);
    f->crc = (uint32_t)crc32(crc32(0L, Z_NULL, 0), (const Bytef *)data, (uInt)len);
    if (c->tar) return tarw_add(c->tar, name, data, len, err);
    sp_pathf(path, sizeof path, "%s/%s", c->dir, name);
    return sp_file_write_atomic(path, data, len, err);
}

/* Renders sample s and writes its files: image, masks, annotation (each encoded and checked in
 * memory first). files[] receives names and CRCs (of the members for a shard). Nothing of a
 * sample counts until its record is written after these. */
static int make_sample(run_ctx *c, smp_sample *s, rec_file *files, int *nfiles, char **summary,
                       sp_err *err)
{
    const pl_result *res;
    if (pl_run(c->pl, s, &res, err)) return -1;
    jw sw;
    jw_init(&sw);
    wr_summary(&sw, res);
    free(*summary);
    *summary = jw_ok(&sw) ? strdup(sw.buf) : NULL;
    jw_free(&sw);
    if (!*summary) return sp_err_set(err, "out of memory");
    int nf = 0, rc = 0;
    char id[32], name[64];
    snprintf(id, sizeof id, "%06llu", (unsigned long long)s->index);
    const char *pre_img = c->tar ? "" : "images/", *pre_msk = c->tar ? "" : "masks/";
    const char *pre_ann = c->tar ? "" : "annotations/";
    void *bytes = NULL;
    size_t len = 0;

    int rgb = res->sample->outputs.rgb;
    if (rgb) { /* outputs.rgb = false: no image */
        pl_display(c->pl, res->frame, 0, c->rgb8);
        snprintf(name, sizeof name, "%s%s.%s", pre_img, id, c->ext);
        rc = wr_image_encode(c->ext, res, c->rgb8, (int)rcp_int(c->r, "image.jpeg_quality"), &bytes,
                             &len, err);
        if (!rc) rc = put(c, name, bytes, len, &files[nf++], err);
        free(bytes);
        bytes = NULL;
    }
    if (!rc && c->masks) {
        /* a shard's member keys must differ from the image's, also for image.format = "exr" */
        snprintf(name, sizeof name, c->tar ? "%s%s.masks.exr" : "%s%s.exr", pre_msk, id);
        rc = wr_masks_encode(res, &bytes, &len, err);
        if (!rc) rc = put(c, name, bytes, len, &files[nf++], err);
        free(bytes);
        bytes = NULL;
    }
    if (!rc && c->label_png) {
        const rt_frame *f = res->frame;
        size_t np = (size_t)f->width * (size_t)f->height;
        for (size_t i = 0; i < np; i++) c->lab8[i] = (uint8_t)(f->label[i] < 255 ? f->label[i] : 254);
        snprintf(name, sizeof name, c->tar ? "%s.label.png" : "labels/%s.png", id);
        rc = img_encode_u8("png", f->width, f->height, 1, c->lab8, 0, &bytes, &len, err);
        if (!rc) rc = put(c, name, bytes, len, &files[nf++], err);
        free(bytes);
    }
    if (!rc) {
        char img_name[64];
        snprintf(img_name, sizeof img_name, "images/%s.%s", id, c->ext);
        jw w;
        jw_init(&w);
        wr_annotation(&w, res, !rgb ? NULL : c->tar ? img_name + 7 : img_name);
        snprintf(name, sizeof name, "%s%s.json", pre_ann, id);
        rc = jw_ok(&w) ? put(c, name, w.buf, w.len, &files[nf++], err) : sp_err_set(err, "out of memory");
        jw_free(&w);
    }
    *nfiles = nf;
    return rc;
}

/* Removes temporary files left by killed runs (see sp_file.h for which count as stale) in every
 * folder a run writes: the samples' (files and webdataset layouts), the dataset-level files and
 * the viewer's (view/ and its image folders, written at the end of every run). */
static void remove_stale_temps(const char *dir)
{
    static const char *const subs[] = {"", "images", "annotations", "masks", "labels", "records",
                                       "shards", "splits", "view", "view/img", "view/seg",
                                       "view/tmpl", "view/depth", "status", "locks"};
    for (size_t i = 0; i < sizeof subs / sizeof subs[0]; i++) {
        char d[4096];
        sp_pathf(d, sizeof d, "%s/%s", dir, subs[i]);
        sp_file_remove_stale_temps(d);
    }
}

/* ---- cost ------------------------------------------------------------------------------ */

/* Render cost in core-seconds per pixel-sample, and fixed seconds per sample, measured with
 * bench/bench_dataset on a 2-core machine (recipes/landmarks.toml: 256x256, 32 spp, 4 bounces,
 * strand hair: 5.0 s render + 0.6 s hair and scene per sample on 2 threads; a bald head ~0.12 of
 * that render). A guide for the user before a long run, not a promise: the progress line shows
 * the measured rate. */
#define COST_PIXEL_SAMPLE_HAIR 4.8e-6
#define COST_PIXEL_SAMPLE_BALD 0.6e-6
#define COST_FIXED_HAIR 0.6
#define COST_FIXED_BALD 0.1

static double estimate_seconds(const rcp_recipe *r, int threads)
{
    const rcp_dist *hs = rcp_dist_get(r, "hair.style");
    int hair = 0;
    for (int i = 0; hs && i < rcp_dist_choice_count(hs); i++)
        hair |= strcmp(rcp_dist_choice_name(hs, i), "bald") != 0;
    double px = (double)rcp_int(r, "image.width") * (double)rcp_int(r, "image.height");
    double depth = (double)rcp_int(r, "image.max_depth");
    double per = px * (double)rcp_int(r, "image.spp") * (0.5 + 0.125 * (depth < 12 ? depth : 12)) *
                 (hair ? COST_PIXEL_SAMPLE_HAIR : COST_PIXEL_SAMPLE_BALD) / (threads > 0 ? threads : 1);
    return per + (hair ? COST_FIXED_HAIR : COST_FIXED_BALD);
}

static void fmt_duration(char *b, size_t n, double s)
{
    if (s < 90) snprintf(b, n, "%.1f s", s);
    else if (s < 5400) snprintf(b, n, "%.0f min", s / 60);
    else if (s < 172800) snprintf(b, n, "%.1f h", s / 3600);
    else snprintf(b, n, "%.1f days", s / 86400);
}

int ds_estimate(const rcp_recipe *r, int64_t todo, int threads, char *buf, size_t n)
{
    if (threads <= 0) threads = (int)sysconf(_SC_NPROCESSORS_ONLN);
    double per = estimate_seconds(r, threads);
    char a[32], b[32];
    fmt_duration(a, sizeof a, per);
    fmt_duration(b, sizeof b, per * (double)todo);
    snprintf(buf, n, "%lld sample%s to make at %lldx%lld, %lld spp: about %s each on %d thread%s, "
             "%s in all (an estimate; the progress line measures)", (long long)todo,
             todo == 1 ? "" : "s", (long long)rcp_int(r, "image.width"),
             (long long)rcp_int(r, "image.height"), (long long)rcp_int(r, "image.spp"), a, threads,
             threads == 1 ? "" : "s", b);
    return per > 3600 ? 1 : 0;
}

static double wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Appends s to b (at *l, capacity n) in single quotes for sh. */
static void sh_quote(char *b, size_t n, size_t *l, const char *s)
{
    if (*l + 3 >= n) return;
    b[(*l)++] = '\'';
    for (; *s && *l + 6 < n; s++) {
        if (*s == '\'') { memcpy(b + *l, "'\\''", 4); *l += 4; }
        else b[(*l)++] = *s;
    }
    b[(*l)++] = '\'';
    b[*l] = 0;
}

/* The command that resumes this shard: the run's own command line in its working folder
 * (the program by its absolute path), so every recipe path, --set and -n means the same. */
static void resume_command(cl_progress *p, const ds_opts *o)
{
    char cwd[4096], exe[4096];
    size_t l = 0, n = sizeof p->command;
    p->command[0] = 0;
    if (!o->argv || o->argc < 1 || !getcwd(cwd, sizeof cwd)) return;
    ssize_t el = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (el > 0) exe[el] = 0;
    else snprintf(exe, sizeof exe, "%s", o->argv[0]);
    memcpy(p->command, "cd ", 4);
    l = 3;
    sh_quote(p->command, n, &l, cwd);
    if (l + 4 < n) { memcpy(p->command + l, " && ", 5); l += 4; }
    sh_quote(p->command, n, &l, exe);
    for (int i = 1; i < o->argc && l + 1 < n; i++) {
        p->command[l++] = ' ';
        p->command[l] = 0;
        sh_quote(p->command, n, &l, o->argv[i]);
    }
}

/* manifest.shard-K-of-N.jsonl: the records of shard K's samples below n, in index order. */
static int write_shard_manifest(const char *dir, int k, int nshards, int64_t per, int64_t n,
                                sp_err *err)
{
    char *man = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&man, &len);
    if (!f) return sp_err_set(err, "out of memory");
    int64_t nunits = (n + per - 1) / per;
    int rc = 0;
    for (int64_t u = k; u < nunits && !rc; u += nshards)
        for (int64_t i = u * per; i < (u + 1) * per && i < n && !rc; i++) {
            char path[4096], *rec = NULL;
            size_t rl = 0;
            sp_pathf(path, sizeof path, "%s/records/%06lld.json", dir, (long long)i);
            if (sp_file_read_all(path, &rec, &rl, err)) rc = -1;
            else fwrite(rec, 1, rl, f);
            free(rec);
        }
    if (fclose(f) != 0 && !rc) rc = sp_err_set(err, "out of memory");
    char path[4096];
    sp_pathf(path, sizeof path, "%s/manifest.shard-%d-of-%d.jsonl", dir, k, nshards);
    if (!rc) rc = sp_file_write_atomic(path, man ? man : "", len, err);
    free(man);
    return rc;
}

/* Everything dataset-level, from the records: manifest, splits, metadata, card, COCO, viewer.
 * Written by an unsharded run at its end and by finalize. */
static int write_dataset_level(const rcp_recipe *r, const char *dir, uint64_t run_seed, int wds,
                               const char *ext, int64_t *listed, sp_err *err)
{
    int rc = write_dataset_files(r, dir, run_seed, wds, ext, listed, err);
    if (rc == 0 && rcp_bool(r, "outputs.coco")) rc = write_coco(dir, wds, err);
    /* the HTML viewer is derived data: a failure there is a warning, not a lost run */
    sp_err ve;
    if (rc == 0 && vw_write_html(dir, 500, &ve))
        fprintf(stderr, "sphear-gen: warning: view/ not written: %s\n", ve.msg);
    return rc;
}

static void on_tiles(void *user, int done, int total)
{
    progress_within(user, (double)done / (double)total);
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
    if (n < 1) return sp_err_input(err, "-n %lld: nothing to render (at least 1)", (long long)n);
    if (o->only >= n)
        return sp_err_input(err, "--only %lld: outside 0..%lld (-n %lld)", (long long)o->only,
                            (long long)(n - 1), (long long)n);
    if (o->only >= 0 && wds)
        return sp_err_input(err, "--only rebuilds one sample as plain files: use it with "
                            "--set dataset.layout=files");

    /* every input is checked before anything is written */
    if (pl_check_inputs(r, err)) return -1;
    if (ds_find_model(o->model_path, model_path, sizeof model_path, err)) return -1;
    hm_model *m = NULL;
    if (hm_model_load(model_path, &m, err)) return -1;
    char *lock = NULL;
    size_t locklen = 0;
    char hash[9];
    if (lock_text(r, seed, model_path, &lock, &locklen, err)) { hm_model_free(m); return -1; }
    snprintf(hash, sizeof hash, "%08x", (unsigned)crc32(crc32(0L, Z_NULL, 0), (const Bytef *)lock, (uInt)locklen));

    char sub[4096];
    int masks = rcp_bool(r, "outputs.masks"), label_png = rcp_bool(r, "outputs.label_png");
    const char *subs[] = {"", "/records", wds ? "/shards" : "/images", "/annotations", "/masks", "/labels"};
    int nsubs = wds ? 3 : 6;
    for (int i = 0; i < nsubs; i++) {
        if ((i == 4 && !masks) || (i == 5 && !label_png)) continue;
        sp_pathf(sub, sizeof sub, "%s%s", dir, subs[i]);
        if (sp_mkdirs(sub, err)) { hm_model_free(m); free(lock); return -1; }
    }
    int lrc = open_lock(dir, lock, locklen, hash, err);
    free(lock);
    if (lrc || write_labels(dir, r, m, err)) {
        hm_model_free(m);
        return -1;
    }
    remove_stale_temps(dir);
    /* one process per shard (an unsharded run is shard 0 of 1); --only rebuilds one sample */
    cl_lock *shard_lock = NULL;
    if (o->only < 0 && cl_lock_take(dir, sk, sn, &shard_lock, err)) {
        hm_model_free(m);
        return -1;
    }

    run_ctx c = {r, dir, NULL, NULL, NULL, masks, label_png, NULL, NULL, ""};
    const char *fmt = rcp_string(r, "image.format");
    c.ext = !strcmp(fmt, "jpeg") ? "jpg" : fmt;
    expect x = {hash, seed, c.ext, rcp_bool(r, "outputs.rgb"), masks, label_png, wds};
    c.pl = pl_new(r, m, o->threads, err);
    int w = (int)rcp_int(r, "image.width"), h = (int)rcp_int(r, "image.height");
    c.rgb8 = malloc((size_t)w * (size_t)h * 4);
    c.lab8 = malloc((size_t)w * (size_t)h);
    smp_sample s;
    int rc = 0;
    if (!c.pl || !c.rgb8 || !c.lab8 || smp_init(&s, r, err)) {
        if (c.pl && (!c.rgb8 || !c.lab8)) sp_err_set(err, "out of memory");
        pl_free(c.pl);
        free(c.rgb8);
        free(c.lab8);
        hm_model_free(m);
        cl_lock_release(shard_lock);
        return -1;
    }

    /* Units of work: single samples (files) or whole shards (webdataset); --shard K/N takes
     * the units u with u % N == K; --only I the unit I alone. */
    int64_t nunits = (n + per - 1) / per;
    int64_t u0 = o->only >= 0 ? o->only : sk, ustep = o->only >= 0 ? nunits : sn;
    int64_t todo = 0;
    for (int64_t u = u0; u < nunits; u += ustep) todo += (u + 1) * per <= n ? per : n - u * per;
    char est[512];
    ds_estimate(r, todo, o->threads, est, sizeof est);
    fprintf(stderr, "sphear-gen: %s\n", est);
    cl_progress cp;
    memset(&cp, 0, sizeof cp);
    cp.k = sk;
    cp.n = sn;
    cp.count = n;
    cp.todo = todo;
    cp.state = "running";
    cp.started = cp.updated = wall_s();
    cl_progress_read_runs(dir, sk, sn, &cp.runs);
    cp.runs++;
    resume_command(&cp, o);
    snprintf(cp.recipe, sizeof cp.recipe, "%s", rcp_path(r));
    double last_status = 0;
    progress pr;
    progress_start(&pr, "sphear-gen", todo);
    pl_set_progress(c.pl, on_tiles, &pr);
    rec_file (*files)[DS_MAX_FILES] = calloc((size_t)per, sizeof *files);
    int *nfiles = calloc((size_t)per, sizeof *nfiles);
    char **summ = calloc((size_t)per, sizeof *summ);
    if (!files || !nfiles || !summ) rc = sp_err_set(err, "out of memory");
    for (int64_t u = u0; u < nunits && rc == 0; u += ustep) {
        int64_t i0 = u * per, i1 = i0 + per < n ? i0 + per : n;
        int done = o->only < 0;
        verified vc = {"", ""};
        for (int64_t i = i0; i < i1 && done > 0; i++) done = sample_done(dir, (uint64_t)i, &x, &vc, err);
        if (done < 0) { rc = -1; break; }
        if (done) {
            for (int64_t i = i0; i < i1; i++) progress_step(&pr, 1);
            cp.done += i1 - i0;
            continue;
        }
        if (o->only < 0 && progress_now() - last_status >= 5) { /* every 5 s at most */
            sp_err se;
            cp.updated = wall_s();
            if (cl_progress_write(dir, &cp, &se))
                fprintf(stderr, "sphear-gen: warning: %s\n", se.msg);
            last_status = progress_now();
        }
        if (wds) {
            sp_pathf(c.tar_name, sizeof c.tar_name, "shards/shard-%06lld.tar", (long long)u);
            sp_pathf(sub, sizeof sub, "%s/%s", dir, c.tar_name);
            c.tar = tarw_open(sub, err);
            if (!c.tar) { rc = -1; break; }
        }
        for (int64_t i = i0; i < i1 && rc == 0; i++) {
            if (smp_draw(&s, seed, (uint64_t)i, err) ||
                make_sample(&c, &s, files[i - i0], &nfiles[i - i0], &summ[i - i0], err)) {
                sp_err_prefix(err, "sample %lld", (long long)i);
                rc = -1;
                break;
            }
            if (!wds) rc = write_record(dir, hash, &s, summ[0], files[0], nfiles[0], NULL, 0, err);
            progress_step(&pr, 0);
        }
        if (wds) {
            if (rc) {
                tarw_abort(c.tar);
            } else {
                rec_file shard;
                sp_pathf(shard.name, sizeof shard.name, "%s", c.tar_name);
                rc = tarw_close(c.tar, err);
                /* read back from disk: the record holds the CRC of what is there */
                if (!rc) rc = wr_file_crc(sub, &shard.crc, err);
                /* the shard's records, after the shard itself is in place */
                for (int64_t i = i0; i < i1 && rc == 0; i++) {
                    s.index = (uint64_t)i;
                    s.seed = sp_hash2(seed, (uint64_t)i);
                    rc = write_record(dir, hash, &s, summ[i - i0], &shard, 1, files[i - i0],
                                      nfiles[i - i0], err);
                }
            }
            c.tar = NULL;
        }
        if (rc == 0) {
            cp.done += i1 - i0;
            cp.made += i1 - i0;
        }
    }
    for (int64_t k = 0; summ && k < per; k++) free(summ[k]);
    free(summ);
    free(files);
    free(nfiles);
    progress_finish(&pr);
    if (o->only < 0) {
        sp_err se;
        cp.updated = wall_s();
        cp.state = rc ? "failed" : "finished";
        if (rc) snprintf(cp.error, sizeof cp.error, "%.500s", err->msg);
        if (cl_progress_write(dir, &cp, &se)) fprintf(stderr, "sphear-gen: warning: %s\n", se.msg);
    }
    if (rc == 0 && sn > 1) {
        /* many writers: this shard's own manifest; the dataset-level files are finalize's */
        rc = write_shard_manifest(dir, sk, sn, per, n, err);
        if (rc == 0)
            fprintf(stderr, "sphear-gen: shard %d/%d complete (manifest.shard-%d-of-%d.jsonl); when "
                    "every shard is, 'sphear-gen finalize %s' writes manifest.jsonl, splits and "
                    "exports\n", sk, sn, sk, sn, dir);
    } else if (rc == 0) {
        int64_t listed = 0;
        rc = write_dataset_level(r, dir, seed, wds, c.ext, &listed, err);
    }
    cl_lock_release(shard_lock);
    smp_free(&s);
    pl_free(c.pl);
    free(c.rgb8);
    free(c.lab8);
    hm_model_free(m);
    return rc;
}

/* ---- finalize ------------------------------------------------------------------------- */

/* Cross-checks every manifest.shard-K-of-N.jsonl against the verified records: each line must be
 * its sample's record byte for byte (a shard writes its manifest from the records at its end).
 * Reports each disagreement (at most 20 lines) on rep; *lines gets the lines checked, *files the
 * manifests read. Returns the number of disagreeing lines, or -1 with err filled. */
static int64_t check_shard_manifests(const char *dir, int64_t count, FILE *rep, int64_t *lines,
                                     int *files, sp_err *err)
{
    *lines = 0;
    *files = 0;
    DIR *dh = opendir(dir);
    if (!dh) return sp_err_set(err, "%s: cannot open (%s)", dir, strerror(errno));
    int64_t bad = 0;
    struct dirent *e;
    while ((e = readdir(dh)) && bad >= 0) {
        int k, n, used = 0;
        if (sscanf(e->d_name, "manifest.shard-%d-of-%d.jsonl%n", &k, &n, &used) != 2 || e->d_name[used]) continue;
        char path[4400], *text = NULL;
        size_t len = 0;
        sp_pathf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (sp_file_read_all(path, &text, &len, err)) { bad = -1; break; }
        (*files)++;
        int64_t lineno = 0;
        for (char *line = text, *end; line < text + len; line = end + 1) {
            end = memchr(line, '\n', (size_t)(text + len - line));
            if (!end) end = text + len;
            lineno++;
            (*lines)++;
            const char *why = NULL;
            char rpath[4096], *rec = NULL;
            size_t rl = 0;
            *end = 0;
            cJSON *j = cJSON_Parse(line);
            const cJSON *ji = cJSON_GetObjectItemCaseSensitive(j, "index");
            int64_t idx = cJSON_IsNumber(ji) ? (int64_t)ji->valuedouble : -1;
            sp_err re;
            if (idx < 0) why = "not a record";
            else if (idx >= count) why = "a sample beyond the dataset's count";
            else if (sp_pathf(rpath, sizeof rpath, "%s/records/%06lld.json", dir, (long long)idx),
                     sp_file_read_all(rpath, &rec, &rl, &re)) why = "its record is missing";
            else if (rl != (size_t)(end - line) + 1 || memcmp(rec, line, (size_t)(end - line)))
                why = "differs from its record (written by another run of the shard?)";
            if (why && bad++ < 20)
                fprintf(rep, "manifest: %s line %lld (sample %lld): %s\n", e->d_name, (long long)lineno,
                        (long long)idx, why);
            free(rec);
            cJSON_Delete(j);
        }
        free(text);
    }
    closedir(dh);
    return bad;
}

int ds_finalize(const char *dir, int64_t count, FILE *rep, int64_t *missing, sp_err *err)
{
    *missing = 0;
    int rc = 0;
    if (strlen(dir) > 3000) return sp_err_set(err, "%.60s...: dataset path too long", dir);
    char path[4096];
    sp_pathf(path, sizeof path, "%s/recipe.lock.toml", dir);
    if (!sp_path_exists_file(path))
        return sp_err_input(err, "%s: no dataset here (no recipe.lock.toml; the runs write it first)", dir);
    /* the lock is the resolved recipe the runs used; its CRC is their recipe hash */
    char *lock = NULL;
    size_t locklen = 0;
    if (sp_file_read_all(path, &lock, &locklen, err)) return -1;
    char hash[9];
    snprintf(hash, sizeof hash, "%08x", (unsigned)crc32(crc32(0L, Z_NULL, 0), (const Bytef *)lock, (uInt)locklen));
    const char *rs = strstr(lock, "# run_seed = ");
    if (!rs) {
        free(lock);
        return sp_err_input(err, "%s: no '# run_seed = ' line: not a lock written by sphear-gen", path);
    }
    uint64_t seed = strtoull(rs + 13, NULL, 10);
    /* named as the runs' recipe (the card says which recipe made the set) */
    char name[4096];
    if (cl_recorded_recipe(dir, name, sizeof name)) snprintf(name, sizeof name, "%s", path);
    rcp_recipe *r = NULL;
    rc = rcp_load_string(lock, locklen, name, dir, NULL, 0, &r, err);
    free(lock);
    if (rc) return sp_err_prefix(err, "%s", path);
    if (count < 0) {
        int found = cl_recorded_count(dir, &count, err);
        if (found < 0) { rcp_free(r); return -1; }
        if (!found) count = rcp_int(r, "dataset.count");
    }
    int wds = !strcmp(rcp_string(r, "dataset.layout"), "webdataset");
    int64_t per = wds ? rcp_int(r, "dataset.shard_size") : 1;
    const char *fmt = rcp_string(r, "image.format");
    const char *ext = !strcmp(fmt, "jpeg") ? "jpg" : fmt;
    expect x = {hash, seed, ext, rcp_bool(r, "outputs.rgb"), rcp_bool(r, "outputs.masks"),
                rcp_bool(r, "outputs.label_png"), wds};
    int64_t nunits = (count + per - 1) / per, shown = 0;
    /* the commands that make the missing samples: one per shard that owns some */
    char (*cmds)[2048] = NULL;
    size_t ncmds = 0;
    for (int64_t u = 0; u < nunits && !rc; u++) {
        int64_t i0 = u * per, i1 = i0 + per < count ? i0 + per : count;
        verified vc = {"", ""};
        int done = 1;
        for (int64_t i = i0; i < i1 && done > 0; i++) done = sample_done(dir, (uint64_t)i, &x, &vc, err);
        if (done < 0) { rc = -1; break; }
        if (done) continue;
        *missing += i1 - i0;
        if (shown++ < 20) {
            if (wds)
                fprintf(rep, "missing: shards/shard-%06lld.tar (samples %06lld..%06lld)\n",
                        (long long)u, (long long)i0, (long long)(i1 - 1));
            else
                fprintf(rep, "missing: sample %06lld\n", (long long)i0);
        }
        char cmd[2048];
        if (cl_resume_command(dir, u, cmd, sizeof cmd))
            snprintf(cmd, sizeof cmd, "(no shard recorded a command for sample %06lld: run the "
                     "command that made the others again, with the same recipe, -o, -n, --seed "
                     "and --set; add --only %lld for this sample alone)", (long long)i0,
                     (long long)i0);
        size_t q = 0;
        while (q < ncmds && strcmp(cmds[q], cmd)) q++;
        if (q == ncmds && ncmds < 4096) {
            char (*nc)[2048] = realloc(cmds, (ncmds + 1) * sizeof *cmds);
            if (!nc) { rc = sp_err_set(err, "out of memory"); break; }
            cmds = nc;
            memcpy(cmds[ncmds++], cmd, sizeof cmd);
        }
    }
    if (!rc && *missing) {
        if (shown > 20) fprintf(rep, "missing: ... (%lld more)\n", (long long)(shown - 20));
        fprintf(rep, "%s: %lld of %lld samples missing or damaged (nothing written); make them "
                "with (each resumes: it makes exactly what is missing), then finalize again:\n",
                dir, (long long)*missing, (long long)count);
        for (size_t q = 0; q < ncmds; q++) fprintf(rep, "  %s\n", cmds[q]);
    } else if (!rc) {
        int64_t lines = 0, listed = 0;
        int files = 0;
        int64_t bad = check_shard_manifests(dir, count, rep, &lines, &files, err);
        if (bad < 0) {
            rc = -1;
        } else if (bad) {
            /* the records (whose files were just verified) are the truth; a shard manifest
             * that disagrees was left by another run: the set is not one whole yet */
            *missing = bad;
            fprintf(rep, "%s: %lld of %lld lines of the shard manifests disagree with records/ "
                    "(nothing written); rerun the shards named above with the command that made "
                    "the set (a complete shard only rewrites its manifest), or delete the stale "
                    "manifest.shard-*.jsonl of a sharding no longer used, then finalize again\n",
                    dir, (long long)bad, (long long)lines);
        } else {
            rc = write_dataset_level(r, dir, seed, wds, ext, &listed, err);
            if (!rc)
                fprintf(rep, "%s: all %lld samples present, every CRC matches; %d shard manifest%s "
                        "(%lld lines) agree with the records; wrote manifest.jsonl (%lld records), "
                        "splits/, %s%sREADME.md%s\n", dir, (long long)count, files,
                        files == 1 ? "" : "s", (long long)lines, (long long)listed,
                        wds ? "shards-{train,val,test}.txt, " : "", wds ? "" : "metadata.jsonl, ",
                        rcp_bool(r, "outputs.coco") ? ", coco_keypoints.json, view/" : ", view/");
        }
    }
    free(cmds);
    rcp_free(r);
    return rc;
}
