/* test_toml_suite: the official toml-test suite (TOML 1.0.0 list) through the real binary.
 *
 * Every case in tests/files-toml-1.0.0 is decoded by `$SPHEAR_BIN toml-decode --batch` (one
 * process for the whole list: starting the binary costs ~0.5 s of dynamic linking, far more
 * than the parse), and every 100th case also through the one-document toml-test protocol
 * (`toml-decode` with the case on stdin), which must agree. Valid cases must exit 0 with tagged
 * JSON equal to the case's .json, compared as toml-test does (objects as unordered maps,
 * integers and floats by value, nan equal to nan, date-times normalised); invalid cases must
 * exit 1 (a crash or any other code fails).
 * Suite location: $TOML_TEST_DIR, else ../shared/toml-test beside the checkout
 * ($SPHEAR_SOURCE_DIR/../shared/toml-test). A missing suite is a failure, never a silent pass. */
#include <cjson/cJSON.h>
#include <ctype.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "sp_test.h"

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *b = malloc(cap);
    for (;;) {
        if (n + 1 >= cap) b = realloc(b, cap *= 2);
        size_t got = fread(b + n, 1, cap - n - 1, f);
        if (!got) break;
        n += got;
    }
    fclose(f);
    b[n] = 0;
    if (len) *len = n;
    return b;
}

/* Runs bin toml-decode with stdin from path; returns the exit code (-1 for a signal) and the
 * captured stdout in *out (malloc'd). */
static int run_decode(const char *bin, const char *path, const char *arg, char **out)
{
    int fd[2];
    REQUIRE(pipe(fd) == 0, "pipe");
    pid_t pid = fork();
    REQUIRE(pid >= 0, "fork");
    if (pid == 0) {
        int in = open(path, O_RDONLY);
        int dn = open("/dev/null", O_WRONLY);
        if (in < 0 || dn < 0) _exit(127);
        dup2(in, 0);
        dup2(fd[1], 1);
        dup2(dn, 2);
        close(fd[0]);
        close(fd[1]);
        execl(bin, bin, "toml-decode", arg, (char *)NULL);
        _exit(127);
    }
    close(fd[1]);
    size_t cap = 4096, n = 0;
    char *b = malloc(cap);
    for (;;) {
        if (n + 1 >= cap) b = realloc(b, cap *= 2);
        ssize_t got = read(fd[0], b + n, cap - n - 1);
        if (got <= 0) break;
        n += (size_t)got;
    }
    b[n] = 0;
    close(fd[0]);
    int st;
    waitpid(pid, &st, 0);
    *out = b;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* RFC 3339 text in a canonical form: upper case, 'T' separator, fraction without trailing
 * zeros. */
static void norm_dt(const char *s, char *o, size_t n)
{
    size_t k = 0;
    for (size_t i = 0; s[i] && k + 1 < n; i++) {
        char c = (char)toupper((unsigned char)s[i]);
        if (i == 10 && c == ' ') c = 'T';
        o[k++] = c;
    }
    o[k] = 0;
    char *dot = strchr(o, '.');
    if (dot) {
        char *e = dot + 1;
        while (isdigit((unsigned char)*e)) e++;
        char *z = e;
        while (z > dot + 1 && z[-1] == '0') z--;
        if (z == dot + 1) z = dot;
        memmove(z, e, strlen(e) + 1);
    }
}

static int is_tagged(const cJSON *o)
{
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(o, "type");
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, "value");
    return cJSON_IsObject(o) && cJSON_GetArraySize(o) == 2 && cJSON_IsString(t) && cJSON_IsString(v);
}

static int same(const cJSON *a, const cJSON *b, char *why, size_t wn)
{
    if (is_tagged(a) || is_tagged(b)) {
        if (!is_tagged(a) || !is_tagged(b)) { snprintf(why, wn, "value vs table/array"); return 0; }
        const char *ta = cJSON_GetObjectItemCaseSensitive(a, "type")->valuestring;
        const char *tb = cJSON_GetObjectItemCaseSensitive(b, "type")->valuestring;
        const char *va = cJSON_GetObjectItemCaseSensitive(a, "value")->valuestring;
        const char *vb = cJSON_GetObjectItemCaseSensitive(b, "value")->valuestring;
        if (strcmp(ta, tb)) { snprintf(why, wn, "type %s vs %s", ta, tb); return 0; }
        int ok;
        if (!strcmp(ta, "integer")) ok = strtoll(va, NULL, 10) == strtoll(vb, NULL, 10);
        else if (!strcmp(ta, "float")) {
            double x = strtod(va, NULL), y = strtod(vb, NULL);
            ok = (isnan(x) && isnan(y)) || x == y;
        } else if (!strncmp(ta, "date", 4) || !strncmp(ta, "time", 4)) {
            char x[64], y[64];
            norm_dt(va, x, sizeof x);
            norm_dt(vb, y, sizeof y);
            ok = !strcmp(x, y);
        } else ok = !strcmp(va, vb);
        if (!ok) snprintf(why, wn, "%s value '%s' vs '%s'", ta, va, vb);
        return ok;
    }
    if (cJSON_IsArray(a) != cJSON_IsArray(b) || cJSON_IsObject(a) != cJSON_IsObject(b)) {
        snprintf(why, wn, "array vs table");
        return 0;
    }
    if (cJSON_GetArraySize(a) != cJSON_GetArraySize(b)) {
        snprintf(why, wn, "size %d vs %d", cJSON_GetArraySize(a), cJSON_GetArraySize(b));
        return 0;
    }
    if (cJSON_IsArray(a)) {
        for (int i = 0; i < cJSON_GetArraySize(a); i++)
            if (!same(cJSON_GetArrayItem(a, i), cJSON_GetArrayItem(b, i), why, wn)) return 0;
        return 1;
    }
    const cJSON *e;
    cJSON_ArrayForEach(e, a)
    {
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(b, e->string);
        if (!o) { snprintf(why, wn, "missing key '%s'", e->string); return 0; }
        if (!same(e, o, why, wn)) return 0;
    }
    return 1;
}

int main(void)
{
    const char *bin = sp_test_need_env("SPHEAR_BIN");
    char dir[2048] = "";
    const char *env = getenv("TOML_TEST_DIR");
    const char *src = sp_test_need_env("SPHEAR_SOURCE_DIR");
    char cand[2][2000];
    snprintf(cand[0], sizeof cand[0], "%s", env ? env : "");
    snprintf(cand[1], sizeof cand[1], "%s/../shared/toml-test", src);
    for (int i = 0; i < 2 && !dir[0]; i++) {
        if (!cand[i][0]) continue;
        char list[2100];
        int w = snprintf(list, sizeof list, "%s/tests/files-toml-1.0.0", cand[i]);
        if (w > 0 && (size_t)w < sizeof list && access(list, R_OK) == 0 &&
            snprintf(dir, sizeof dir, "%s", cand[i]) >= (int)sizeof dir)
            dir[0] = 0;
        if (i == 0) break; /* an explicit TOML_TEST_DIR must be right */
    }
    if (!dir[0]) {
        fprintf(stderr, "toml-test suite not found: set TOML_TEST_DIR to the toml-test checkout "
                        "(looked for tests/files-toml-1.0.0 under %s%s%s)\n",
                env ? env : "", env ? ", " : "", cand[1]);
        return 1;
    }
    REQUIRE(access(bin, X_OK) == 0, "SPHEAR_BIN '%s' is not executable", bin);
    char list[2100];
    REQUIRE(snprintf(list, sizeof list, "%s/tests/files-toml-1.0.0", dir) < (int)sizeof list, "path too long");
    char *names = slurp(list, NULL);
    REQUIRE(names, "cannot read %s", list);
    /* the case list, as absolute paths, for --batch */
    char listf[] = "/tmp/toml_suite_XXXXXX";
    int lfd = mkstemp(listf);
    REQUIRE(lfd >= 0, "mkstemp");
    FILE *lf = fdopen(lfd, "w");
    int ncase = 0;
    for (char *line = strtok(names, "\n"); line; line = strtok(NULL, "\n")) {
        size_t L = strlen(line);
        if (L < 6 || strcmp(line + L - 5, ".toml")) continue;
        fprintf(lf, "%s/tests/%s\n", dir, line);
        ncase++;
    }
    fclose(lf);
    free(names);
    char *batch = NULL;
    int brc = run_decode(bin, listf, "--batch", &batch);
    remove(listf);
    REQUIRE(brc == 0, "%s toml-decode --batch failed (exit %d)", bin, brc);
    int vpass = 0, vn = 0, ipass = 0, in = 0, shown = 0, spot = 0, k = 0;
    char *p = batch;
    size_t prefix = strlen(dir) + strlen("/tests/");
    while (*p) {
        int rc;
        size_t plen;
        int used = 0;
        REQUIRE(sscanf(p, "@@ %d %zu %n", &rc, &plen, &used) == 2 && used > 0, "bad --batch output at '%.40s'", p);
        char *path = p + used;
        char *nl = strchr(path, '\n');
        REQUIRE(nl, "bad --batch record");
        *nl = 0;
        char *out = nl + 1;
        REQUIRE(strlen(out) >= plen, "short --batch record");
        char save = out[plen];
        out[plen] = 0;
        const char *line = strlen(path) > prefix ? path + prefix : path;
        int valid = !strncmp(line, "valid/", 6);
        char why[512] = "";
        int ok;
        if (k++ % 100 == 0) { /* the one-document protocol must agree */
            char *o2 = NULL;
            int rc2 = run_decode(bin, path, NULL, &o2);
            CHECK(rc2 == rc && (rc != 0 || !strcmp(o2, out)), "%s: toml-decode on stdin disagrees with --batch (exit %d vs %d)",
                  line, rc2, rc);
            free(o2);
            spot++;
        }
        if (valid) {
            char jpath[4400];
            vn++;
            snprintf(jpath, sizeof jpath, "%.*s.json", (int)strlen(path) - 5, path);
            char *exp = slurp(jpath, NULL);
            REQUIRE(exp, "cannot read %s", jpath);
            cJSON *je = cJSON_Parse(exp), *ja = rc == 0 ? cJSON_Parse(out) : NULL;
            REQUIRE(je, "bad JSON in %s", jpath);
            if (rc != 0) { ok = 0; snprintf(why, sizeof why, "rejected (exit %d): %.300s", rc, out); }
            else if (!ja) { ok = 0; snprintf(why, sizeof why, "output is not JSON"); }
            else ok = same(je, ja, why, sizeof why);
            cJSON_Delete(je);
            cJSON_Delete(ja);
            free(exp);
            vpass += ok;
        } else {
            in++;
            ok = rc == 1;
            if (!ok) snprintf(why, sizeof why, rc == 0 ? "accepted" : "exit code %d (expected 1)", rc);
            ipass += ok;
        }
        if (!ok && shown++ < 60) fprintf(stderr, "FAIL %s: %s\n", line, why);
        out[plen] = save;
        p = out + plen;
        if (*p == '\n') p++;
    }
    free(batch);
    CHECK(vn + in == ncase, "--batch answered %d of %d cases", vn + in, ncase);
    printf("(every case through %s toml-decode --batch; %d also through the stdin protocol)\n", bin, spot);
    printf("toml-test 1.0.0: valid %d/%d, invalid %d/%d\n", vpass, vn, ipass, in);
    CHECK(vn > 0 && in > 0, "empty list");
    CHECK(vpass == vn, "valid cases failed");
    CHECK(ipass == in, "invalid cases failed");
    return sp_test_result();
}
