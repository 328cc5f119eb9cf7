/* `sphear-gen scene export` end to end: the files of sample 2 of recipes/quickstart.toml read
 * back against the pipeline's own evaluation of the same sample (white-box: the level-of-detail
 * strands through pipeline_stages.h) and against the dataset command's annotation of it:
 * - head.obj: vertex count and every position equal the posed head; the triangle count is the
 *   rendered one; every group names a material of materials.json;
 * - scene.json: K, R, t equal the pipeline's camera; the exported 3D landmarks projected with
 *   the exported K, R, t land on the annotation's landmarks_2d;
 * - strands.bin: the strand count, per-strand point counts and every point (with radius) equal
 *   the pipeline's strands;
 * - textures: each map of materials.json decodes to the size and channels of its appearance map,
 *   the face albedo with its rows flipped (top row = v 1);
 * - the command line: --help exits 0, --only outside dataset.count exits 2, a missing recipe 3. */
#include <cjson/cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "gen_util.h"
#include "hm.h"
#include "img.h"
#include "pipeline.h"
#include "pipeline_stages.h"
#include "recipe.h"
#include "sample.h"
#include "sp_test.h"

#define INDEX 2

static cJSON *read_json(const char *path)
{
    size_t len;
    char *t = gu_read(path, &len);
    if (!t) return NULL;
    cJSON *j = cJSON_Parse(t);
    free(t);
    return j;
}

static double num_at(const cJSON *a, int i) { return cJSON_GetArrayItem(a, i)->valuedouble; }

int main(void)
{
    const char *bin = sp_test_need_env("SPHEAR_BIN");
    const char *src = sp_test_need_env("SPHEAR_SOURCE_DIR");
    const char *mp = sp_test_need_env("SPHEAR_MODEL");
    char recipe[4096], tmp[] = "/tmp/sp_scene_export_XXXXXX", dir[4200], ds[4200], path[8400];
    sp_pathf(recipe, sizeof recipe, "%s/recipes/quickstart.toml", src);
    REQUIRE(mkdtemp(tmp), "mkdtemp");
    sp_pathf(dir, sizeof dir, "%s/scene", tmp);
    sp_pathf(ds, sizeof ds, "%s/ds", tmp);

    /* the command line */
    CHECK(gu_run(NULL, "'%s' scene export --help >/dev/null", bin) == 0, "--help");
    CHECK(gu_run(NULL, "'%s' scene --help >/dev/null", bin) == 0, "scene --help");
    CHECK(gu_run("/dev/null", "'%s' scene export '%s' --only 8 -o '%s/bad'", bin, recipe, tmp) == 2,
          "--only 8 of 8 samples: exit 2");
    CHECK(gu_run("/dev/null", "'%s' scene export '%s' --only -1 -o '%s/bad'", bin, recipe, tmp) == 2, "--only -1");
    CHECK(gu_run("/dev/null", "'%s' scene export '%s' -o '%s/bad'", bin, recipe, tmp) == 2, "no --only");
    CHECK(gu_run("/dev/null", "'%s' scene export '%s/none.toml' --only 0 -o '%s/bad'", bin, tmp, tmp) == 3,
          "missing recipe: exit 3");
    CHECK(gu_run("/dev/null", "'%s' scene frobnicate", bin) == 2, "unknown scene subcommand");

    REQUIRE(gu_run(NULL, "'%s' scene export '%s' --only %d -o '%s'", bin, recipe, INDEX, dir) == 0, "export");
    REQUIRE(gu_run(NULL, "'%s' '%s' --only %d -o '%s' >/dev/null", bin, recipe, INDEX, ds) == 0, "dataset");

    /* the same sample through the pipeline, in process */
    sp_err err;
    hm_model *m;
    rcp_recipe *r;
    REQUIRE(hm_model_load(mp, &m, &err) == 0, "%s", err.msg);
    REQUIRE(rcp_load(recipe, NULL, 0, &r, &err) == 0, "%s", err.msg);
    pl_pipeline *pl = pl_new(r, m, 2, &err);
    REQUIRE(pl, "%s", err.msg);
    smp_sample s;
    REQUIRE(smp_init(&s, r, &err) == 0, "%s", err.msg);
    const pl_result *res;
    REQUIRE(smp_draw(&s, (uint64_t)rcp_int(r, "dataset.seed"), INDEX, &err) == 0 && pl_run(pl, &s, &res, &err) == 0,
            "%s", err.msg);
    const hm_head *h = res->head;

    /* scene.json */
    sp_pathf(path, sizeof path, "%s/scene.json", dir);
    cJSON *sj = read_json(path);
    REQUIRE(sj, "%s does not parse", path);
    CHECK(!strcmp(cJSON_GetObjectItem(sj, "format")->valuestring, "sphear-gen scene 1"), "format");
    const cJSON *cam = cJSON_GetObjectItem(sj, "camera");
    const cJSON *K = cJSON_GetObjectItem(cam, "K"), *R = cJSON_GetObjectItem(cam, "R"), *t = cJSON_GetObjectItem(cam, "t");
    REQUIRE(K && R && t, "camera K, R, t");
    double k[3][3], rr[3][3], tt[3];
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            k[i][j] = num_at(cJSON_GetArrayItem(K, i), j);
            rr[i][j] = num_at(cJSON_GetArrayItem(R, i), j);
            CHECK(fabs(rr[i][j] - res->cam.R[i][j]) < 1e-8, "R[%d][%d] %g vs %g", i, j, rr[i][j], (double)res->cam.R[i][j]);
        }
        tt[i] = num_at(t, i);
        CHECK(fabs(tt[i] - res->cam.t[i]) < 1e-8, "t[%d]", i);
    }
    CHECK(fabs(k[0][0] - res->cam.fx) < 1e-6 && fabs(k[1][1] - res->cam.fy) < 1e-6 && fabs(k[0][2] - res->cam.cx) < 1e-6 &&
              fabs(k[1][2] - res->cam.cy) < 1e-6 && k[2][2] == 1,
          "K");
    CHECK(cJSON_GetObjectItem(cam, "width")->valueint == 128 && cJSON_GetObjectItem(cam, "height")->valueint == 128, "size");
    const cJSON *rs = cJSON_GetObjectItem(sj, "render");
    CHECK(cJSON_GetObjectItem(rs, "spp")->valueint == 16 && cJSON_GetObjectItem(rs, "max_depth")->valueint == 4,
          "render settings");
    const cJSON *lt = cJSON_GetObjectItem(sj, "lighting");
    CHECK(!strcmp(cJSON_GetObjectItem(lt, "hdri")->valuestring, res->hdri_path), "hdri path");
    CHECK(fabs(cJSON_GetObjectItem(lt, "rotation_deg")->valuedouble - s.lighting.rotation_deg) < 1e-6, "rotation");

    /* landmarks: exported world points through the exported camera = the annotation's */
    sp_pathf(path, sizeof path, "%s/annotations/%06d.json", ds, INDEX);
    cJSON *ann = read_json(path);
    REQUIRE(ann, "%s does not parse", path);
    const cJSON *l2 = cJSON_GetObjectItem(ann, "landmarks_2d"), *l3 = cJSON_GetObjectItem(sj, "landmarks_3d_world");
    REQUIRE(cJSON_GetArraySize(l2) == HM_N_LANDMARKS && cJSON_GetArraySize(l3) == HM_N_LANDMARKS, "landmark arrays");
    double worst = 0;
    for (int i = 0; i < HM_N_LANDMARKS; i++) {
        const cJSON *pw = cJSON_GetArrayItem(l3, i);
        double x[3], c[3];
        for (int j = 0; j < 3; j++) x[j] = num_at(pw, j);
        for (int j = 0; j < 3; j++) c[j] = rr[j][0] * x[0] + rr[j][1] * x[1] + rr[j][2] * x[2] + tt[j];
        double u = k[0][0] * c[0] / c[2] + k[0][2], v = k[1][1] * c[1] / c[2] + k[1][2];
        const cJSON *a = cJSON_GetArrayItem(l2, i);
        double d = hypot(u - num_at(a, 0), v - num_at(a, 1));
        if (d > worst) worst = d;
    }
    printf("landmarks: exported 3D through exported K,R,t vs annotation: max %.5f px\n", worst);
    CHECK(worst < 2e-3, "landmark reprojection %g px", worst);

    /* head.obj */
    sp_pathf(path, sizeof path, "%s/head.obj", dir);
    FILE *f = fopen(path, "r");
    REQUIRE(f, "%s", path);
    char line[512];
    int nv = 0, nf = 0, bad_pos = 0, ngroups = 0;
    char usemtl[64][48];
    int nuse = 0;
    while (fgets(line, sizeof line, f)) {
        if (!strncmp(line, "v ", 2)) {
            float x, y, z;
            if (sscanf(line + 2, "%f %f %f", &x, &y, &z) != 3 || nv >= h->nverts || x != h->pos[3 * nv] ||
                y != h->pos[3 * nv + 1] || z != h->pos[3 * nv + 2])
                bad_pos++;
            nv++;
        } else if (!strncmp(line, "f ", 2)) {
            unsigned a, b, c;
            if (sscanf(line + 2, "%u/", &a) != 1 || sscanf(strchr(line + 2, ' ') + 1, "%u/", &b) != 1 ||
                sscanf(strrchr(line, ' ') + 1, "%u/", &c) != 1 || !a || !b || !c || (int)a > nv || (int)b > nv ||
                (int)c > nv)
                bad_pos++;
            nf++;
        } else if (!strncmp(line, "g ", 2)) {
            ngroups++;
        } else if (!strncmp(line, "usemtl ", 7) && nuse < 64) {
            line[strcspn(line, "\r\n")] = 0;
            size_t ln = strlen(line + 7) < sizeof usemtl[0] - 1 ? strlen(line + 7) : sizeof usemtl[0] - 1;
            memcpy(usemtl[nuse], line + 7, ln);
            usemtl[nuse++][ln] = 0;
        }
    }
    fclose(f);
    const cJSON *mesh = cJSON_GetObjectItem(sj, "mesh");
    printf("head.obj: %d vertices (head %d), %d triangles (head %d, scene %d), %d groups\n", nv, h->nverts, nf, h->ntris,
           cJSON_GetObjectItem(mesh, "triangles")->valueint, ngroups);
    CHECK(nv == h->nverts, "vertex count %d vs %d", nv, h->nverts);
    CHECK(bad_pos == 0, "%d vertices/faces differ from the posed head", bad_pos);
    CHECK(nf == cJSON_GetObjectItem(mesh, "triangles")->valueint && nf > 0 && nf <= h->ntris, "triangle count %d", nf);
    CHECK(nf == sc_builder_triangles(pl->builder), "rendered triangles %d vs %d", nf, sc_builder_triangles(pl->builder));
    CHECK(ngroups >= 10, "one group per part: %d", ngroups);

    /* materials.json and textures */
    sp_pathf(path, sizeof path, "%s/materials.json", dir);
    cJSON *mj = read_json(path);
    REQUIRE(mj, "%s does not parse", path);
    const cJSON *mats = cJSON_GetObjectItem(mj, "materials");
    int nmat = cJSON_GetArraySize(mats), ntex = 0, nhair = 0, face_ok = 0;
    for (int u = 0; u < nuse; u++) {
        int found = 0;
        for (int i = 0; i < nmat; i++)
            found |= !strcmp(cJSON_GetObjectItem(cJSON_GetArrayItem(mats, i), "name")->valuestring, usemtl[u]);
        CHECK(found, "usemtl %s is no material of materials.json", usemtl[u]);
    }
    for (int i = 0; i < nmat; i++) {
        const cJSON *mt = cJSON_GetArrayItem(mats, i);
        CHECK(cJSON_GetObjectItem(mt, "id")->valueint == i, "material ids in order");
        const char *type = cJSON_GetObjectItem(mt, "type")->valuestring;
        nhair += !strcmp(type, "hair");
        static const char *const keys[3] = {"albedo_map", "normal_map", "roughness_map"};
        for (int kk = 0; kk < 3; kk++) {
            const cJSON *tx = cJSON_GetObjectItem(mt, keys[kk]);
            if (!cJSON_IsString(tx)) continue;
            /* which appearance map: "textures/<kind>_<tile>.exr" */
            static const char *const tiles[AP_N_TILES] = {"face", "head", "mouth", "teeth", "eye"};
            const char *name = tx->valuestring + strlen("textures/");
            const ap_image *want = NULL;
            for (int tl = 0; tl < AP_N_TILES; tl++) {
                char nm[64];
                snprintf(nm, sizeof nm, "%s_%s.exr", kk == 0 ? "albedo" : kk == 1 ? "normal" : "roughness", tiles[tl]);
                if (!strcmp(nm, name))
                    want = kk == 0 ? &res->maps->albedo[tl] : kk == 1 ? &res->maps->normal[tl] : &res->maps->roughness[tl];
            }
            CHECK(want != NULL, "texture %s names no appearance map", name);
            sp_pathf(path, sizeof path, "%s/%s", dir, tx->valuestring);
            int w, hh, ch;
            float *px;
            if (img_read_float(path, &w, &hh, &ch, &px, &err)) {
                CHECK(0, "%s", err.msg);
                continue;
            }
            ntex++;
            if (want) {
                CHECK(w == want->w && hh == want->h && ch == want->channels, "%s: %dx%dx%d vs %dx%dx%d", name, w, hh, ch,
                      want->w, want->h, want->channels);
                if (!strcmp(name, "albedo_face.exr") && w == want->w && hh == want->h && ch == want->channels) {
                    size_t row = (size_t)w * (size_t)ch;
                    face_ok = 1;
                    for (int y = 0; y < hh && face_ok; y++)
                        face_ok = !memcmp(px + row * (size_t)y, want->data + row * (size_t)(hh - 1 - y), row * sizeof(float));
                }
            }
            free(px);
        }
    }
    printf("materials: %d (%d hair), textures read %d\n", nmat, nhair, ntex);
    CHECK(ntex >= 5, "textures: %d", ntex);
    CHECK(face_ok, "albedo_face.exr is the face albedo map with rows flipped");
    CHECK(nhair >= 1, "hair materials");

    /* strands.bin */
    sp_pathf(path, sizeof path, "%s/strands.bin", dir);
    size_t blen;
    unsigned char *b = (unsigned char *)gu_read(path, &blen);
    REQUIRE(b && blen >= 24 && !memcmp(b, "SPSTRND1", 8), "strands.bin header");
    int32_t ver, ns;
    int64_t np;
    memcpy(&ver, b + 8, 4);
    memcpy(&ns, b + 12, 4);
    memcpy(&np, b + 16, 8);
    const hr_strands *hs = &pl->strands_lod;
    printf("strands: %d strands, %lld points (pipeline %d, %ld)\n", ns, (long long)np, hs->nstrands, hs->npoints);
    CHECK(ver == 1, "version");
    CHECK(ns == hs->nstrands && ns == res->nstrands && ns > 1000, "strand count %d vs %d", ns, hs->nstrands);
    CHECK(np == hs->npoints, "point count");
    REQUIRE(blen == 24 + 12 * (size_t)ns + 16 * (size_t)np, "strands.bin size %zu", blen);
    const unsigned char *cnt = b + 24, *mat = cnt + 4 * (size_t)ns, *pts = mat + 8 * (size_t)ns;
    int bad = 0;
    long q = 0;
    for (int i = 0; i < ns && i < hs->nstrands; i++) {
        int32_t c, mi;
        memcpy(&c, cnt + 4 * (size_t)i, 4);
        memcpy(&mi, mat + 4 * (size_t)i, 4);
        if (c != hs->count[i] || mi < 0 || mi >= nmat ||
            strcmp(cJSON_GetObjectItem(cJSON_GetArrayItem(mats, mi), "type")->valuestring, "hair"))
            bad++;
        for (long e = hs->first[i]; e < hs->first[i] + hs->count[i] && q < np; e++, q++) {
            float pp[4];
            memcpy(pp, pts + 16 * (size_t)q, 16);
            if (pp[0] != hs->xyz[3 * e] || pp[1] != hs->xyz[3 * e + 1] || pp[2] != hs->xyz[3 * e + 2] || pp[3] != hs->radius[e])
                bad++;
        }
    }
    CHECK(bad == 0, "%d strands or points differ", bad);
    free(b);

    cJSON_Delete(sj);
    cJSON_Delete(ann);
    cJSON_Delete(mj);
    smp_free(&s);
    pl_free(pl);
    rcp_free(r);
    hm_model_free(m);
    gu_run(NULL, "rm -rf '%s'", tmp);
    return sp_test_result();
}
