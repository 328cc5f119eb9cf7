/* model.test_sources: missing or corrupt ICT-FaceKit / FaceMesh sources give errors that name
 * the file and what was expected; the canonical FaceMesh decodes to 468 vertices and 898
 * triangles and corrupt protobuf bytes are rejected. Uses a scratch copy of the ICT folder made
 * of symlinks, with one file broken at a time. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <dirent.h>

#include "fm_canon.h"
#include "hm.h"
#include "sp_file.h"
#include "sp_test.h"

/* An environment variable ctest sets; the test is skipped (exit 77) without it. */
static const char *need_env(const char *name)
{
    const char *v = getenv(name);
    if (!v || !*v) {
        printf("SKIP: $%s not set (ctest sets it; see tests/CMakeLists.txt)\n", name);
        exit(77);
    }
    return v;
}

static const char *ict_src(void)
{
    static char buf[4096];
    const char *e = getenv("ICT_FACEKIT_DIR");
    if (e && *e) return e;
    snprintf(buf, sizeof buf, "%s/../shared/ict-facekit", need_env("SPHEAR_SOURCE_DIR"));
    if (sp_path_exists(buf)) return buf;
    snprintf(buf, sizeof buf, "%s/assets/ict-facekit", need_env("SPHEAR_SOURCE_DIR"));
    if (sp_path_exists(buf)) return buf;
    printf("SKIP: no ICT-FaceKit sources ($ICT_FACEKIT_DIR, $SPHEAR_SOURCE_DIR/../shared/ict-facekit or "
           "$SPHEAR_SOURCE_DIR/assets/ict-facekit)\n");
    exit(77);
}

static void clear_scratch(const char *dst)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/FaceXModel", dst);
    DIR *d = opendir(p);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (e->d_name[0] == '.') continue;
            char q[8192];
            snprintf(q, sizeof q, "%s/%s", p, e->d_name);
            unlink(q);
        }
        closedir(d);
    }
    snprintf(p, sizeof p, "%s/LICENSE", dst);
    unlink(p);
}

/* scratch ICT folder: symlinks to every real file except `skip` */
static void make_scratch(const char *dst, const char *skip)
{
    char p[4096], q[8192], r[8192];
    sp_err err;
    clear_scratch(dst);
    snprintf(p, sizeof p, "%s/FaceXModel", dst);
    REQUIRE(sp_mkdirs(p, &err) == 0, "%s", err.msg);
    snprintf(q, sizeof q, "%s/FaceXModel", ict_src());
    DIR *d = opendir(q);
    REQUIRE(d, "cannot list %s", q);
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.' || strcmp(e->d_name, skip) == 0) continue;
        snprintf(q, sizeof q, "%s/FaceXModel/%s", ict_src(), e->d_name);
        snprintf(r, sizeof r, "%s/%s", p, e->d_name);
        REQUIRE(symlink(q, r) == 0, "symlink %s", r);
    }
    closedir(d);
    snprintf(q, sizeof q, "%s/LICENSE", ict_src());
    snprintf(r, sizeof r, "%s/LICENSE", dst);
    REQUIRE(symlink(q, r) == 0, "symlink %s", r);
}

int main(void)
{
    sp_err err;
    const char *dir = "test-out/model/ict-scratch";
    const char *out = "test-out/model/scratch-model.safetensors";
    char p[4096];

    /* no ICT folder at all */
    CHECK(hm_model_build("test-out/model/no-such-dir", NULL, out, NULL, &err) != 0 && strstr(err.msg, "no-such-dir"),
          "missing ICT dir: %s", err.msg);
    printf("missing dir: %s\n", err.msg);

    /* a missing shape file */
    make_scratch(dir, "identity001.obj.gz");
    CHECK(hm_model_build(dir, NULL, out, NULL, &err) != 0 && strstr(err.msg, "identity001"), "missing shape: %s", err.msg);
    printf("missing shape: %s\n", err.msg);

    /* a corrupt shape file: a bad number on line 3 */
    make_scratch(dir, "identity002.obj.gz");
    snprintf(p, sizeof p, "%s/FaceXModel/identity002.obj", dir);
    REQUIRE(sp_file_write_atomic(p, "# x\nv 0 1 2\nv 0 1 zz\n", 21, &err) == 0, "%s", err.msg);
    CHECK(hm_model_build(dir, NULL, out, NULL, &err) != 0 && strstr(err.msg, "identity002.obj:3:"), "corrupt shape: %s", err.msg);
    printf("corrupt shape: %s\n", err.msg);

    /* a shape with the wrong vertex count */
    REQUIRE(sp_file_write_atomic(p, "v 0 1 2\nv 0 1 3\n", 16, &err) == 0, "%s", err.msg);
    CHECK(hm_model_build(dir, NULL, out, NULL, &err) != 0 && strstr(err.msg, "2 vertices, expected 26719"), "short shape: %s", err.msg);
    printf("short shape: %s\n", err.msg);

    /* a corrupt gzip */
    make_scratch(dir, "identity003.obj.gz");
    snprintf(p, sizeof p, "%s/FaceXModel/identity003.obj.gz", dir);
    {
        char *gz;
        size_t gl;
        snprintf(p, sizeof p, "%s/FaceXModel/identity003.obj.gz", ict_src());
        REQUIRE(sp_file_read_all(p, &gz, &gl, &err) == 0, "%s", err.msg);
        free(gz);
        /* write the first bytes of the real gzip file (raw), truncated */
        FILE *f = fopen(p, "rb");
        REQUIRE(f, "open %s", p);
        char raw[4096];
        size_t n = fread(raw, 1, sizeof raw, f);
        fclose(f);
        for (size_t i = 100; i < n; i++) raw[i] = (char)(raw[i] ^ 0x5a);
        snprintf(p, sizeof p, "%s/FaceXModel/identity003.obj.gz", dir);
        REQUIRE(sp_file_write_atomic(p, raw, n, &err) == 0, "%s", err.msg);
    }
    CHECK(hm_model_build(dir, NULL, out, NULL, &err) != 0 && strstr(err.msg, "identity003"), "corrupt gzip: %s", err.msg);
    printf("corrupt gzip: %s\n", err.msg);
    CHECK(!sp_path_exists(out), "a failed build left a model file");

    /* FaceMesh: missing file, real decode, corrupt bytes */
    CHECK(hm_model_build(ict_src(), "test-out/model/nowhere", out, NULL, &err) != 0 && strstr(err.msg, "nowhere"), "missing facemesh: %s", err.msg);
    printf("missing facemesh: %s\n", err.msg);
    char fmp[4096];
    snprintf(fmp, sizeof fmp, "%s/node_modules/@mediapipe/face_mesh/face_mesh_solution_packed_assets.data",
             need_env("SPHEAR_SOURCE_DIR"));
    static fm_canon c;
    REQUIRE(fm_canon_load(fmp, &c, &err) == 0, "%s", err.msg);
    CHECK(c.nv == 468 && c.nt == 898, "canonical mesh %d/%d", c.nv, c.nt);
    CHECK(c.v[3 * 33] < -4 && c.v[3 * 263] > 4 && c.v[3 * 1 + 2] > 7, "canonical mesh orientation/units");
    unsigned char bad[64] = {0x0a, 0x7f, 0x08, 0x00}; /* canonical_mesh claims 127 bytes, has 2 */
    CHECK(fm_canon_decode(bad, 4, &c, &err) != 0, "truncated protobuf decoded");
    printf("corrupt protobuf: %s\n", err.msg);
    unsigned char nomesh[4] = {0x18, 0x01};
    CHECK(fm_canon_decode(nomesh, 2, &c, &err) != 0 && strstr(err.msg, "no canonical_mesh"), "%s", err.msg);
    clear_scratch(dir);
    return sp_test_result();
}
