/* sp_paths: the data root from $SPHEAR_ROOT or the executable's location (see sp_paths.h). The
 * search is done once (pthread_once) and its result or its error message is kept. */
#define _XOPEN_SOURCE 700 /* realpath */

#include "sp_paths.h"

#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <fnmatch.h>
#include <sys/stat.h>
#include <unistd.h>

static pthread_once_t root_once = PTHREAD_ONCE_INIT;
static char root_dir[PATH_MAX];
static sp_err root_err = {{0}, SP_ERR_INPUT};
static int root_ok;

static int is_file(const char *dir, const char *rel)
{
    char p[PATH_MAX + 64];
    struct stat st;
    if (snprintf(p, sizeof p, "%s/%s", dir, rel) >= (int)sizeof p) return 0;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_checkout(const char *dir)
{
    return is_file(dir, "recipes/default.toml") && is_file(dir, "CMakeLists.txt");
}

static void find_root(void)
{
    const char *env = getenv("SPHEAR_ROOT");
    if (env && *env) {
        char real[PATH_MAX];
        if (!realpath(env, real) || !is_file(real, "recipes/default.toml")) {
            sp_err_input(&root_err, "$SPHEAR_ROOT=%s is not a sphear-gen data folder (no recipes/default.toml)", env);
            return;
        }
        snprintf(root_dir, sizeof root_dir, "%s", real);
        root_ok = 1;
        return;
    }
    char dir[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", dir, sizeof dir - 1);
    if (len <= 0) {
        sp_err_input(&root_err, "cannot find the running executable (/proc/self/exe); set $SPHEAR_ROOT to the sphear-gen checkout or <prefix>/share/sphear-gen");
        return;
    }
    dir[len] = '\0';
    char *slash;
    while ((slash = strrchr(dir, '/')) != NULL) {
        *slash = '\0';
        const char *d = slash == dir ? "/" : dir;
        if (is_checkout(d)) {
            snprintf(root_dir, sizeof root_dir, "%s", d);
            root_ok = 1;
            return;
        }
        char share[PATH_MAX + 32];
        if (snprintf(share, sizeof share, "%s/share/sphear-gen", d) < (int)sizeof share &&
            strlen(share) < sizeof root_dir && is_file(share, "recipes/default.toml")) {
            memcpy(root_dir, share, strlen(share) + 1);
            root_ok = 1;
            return;
        }
        if (slash == dir) break;
    }
    sp_err_input(&root_err, "no sphear-gen data folder above the executable (a checkout with recipes/default.toml, or <prefix>/share/sphear-gen); set $SPHEAR_ROOT");
}

int sp_root_dir(char *out, size_t n, sp_err *err)
{
    pthread_once(&root_once, find_root);
    if (!root_ok) {
        if (err) *err = root_err;
        return -1;
    }
    if (snprintf(out, n, "%s", root_dir) >= (int)n) return sp_err_set(err, "path too long: %s", root_dir);
    return 0;
}

int sp_root_path(const char *rel, char *out, size_t n, sp_err *err)
{
    char root[PATH_MAX];
    if (sp_root_dir(root, sizeof root, err)) return -1;
    if (snprintf(out, n, "%s/%s", root, rel) >= (int)n) return sp_err_set(err, "path too long: %s/%s", root, rel);
    return 0;
}

int sp_model_path(const char *explicit_path, char *out, size_t n, const char **source, sp_err *err)
{
    const char *src = "--model", *p = explicit_path;
    if (!p || !*p) {
        src = "$SPHEAR_MODEL";
        p = getenv("SPHEAR_MODEL");
    }
    if (p && *p) {
        if (source) *source = src;
        if (snprintf(out, n, "%s", p) >= (int)n) return sp_err_input(err, "model path too long: %s", p);
        return 0;
    }
    if (source) *source = "default";
    return sp_root_path("assets/sphear-head.safetensors", out, n, err);
}

static int ends_with(const char *s, const char *e)
{
    size_t a = strlen(s), b = strlen(e);
    return a >= b && !strcmp(s + a - b, e);
}

int sp_find_hdri(const char *item, const char *const *dirs, int ndirs, char *out, size_t n, sp_err *err)
{
    if (strchr(item, '/') || ends_with(item, ".exr") || ends_with(item, ".hdr")) {
        if (snprintf(out, n, "%s", item) >= (int)n) return sp_err_input(err, "HDRI path too long: %s", item);
        return 0;
    }
    for (int i = 0; i < ndirs; i++) {
        struct stat st;
        if (snprintf(out, n, "%s/%s.exr", dirs[i], item) >= (int)n) continue;
        if (stat(out, &st) == 0 && S_ISREG(st.st_mode)) return 0;
    }
    char list[600] = "";
    size_t o = 0;
    for (int i = 0; i < ndirs && o + 8 < sizeof list; i++) {
        int w = snprintf(list + o, sizeof list - o, "%s%s", i ? ", " : "", dirs[i]);
        if (w < 0 || (size_t)w >= sizeof list - o) break;
        o += (size_t)w;
    }
    return sp_err_input(err, "no %s.exr in %s%s", item, ndirs ? list : "(no search folders)",
                        ndirs ? "; is the blender-data package installed?" : "");
}

/* ---- file sets ------------------------------------------------------------------------- */

static int has_wildcard(const char *s) { return strpbrk(s, "*?[") != NULL; }

int sp_path_is_pattern(const char *item)
{
    size_t n = strlen(item);
    if (!n) return 0;
    const char *base = strrchr(item, '/');
    if (has_wildcard(base ? base + 1 : item) || item[n - 1] == '/') return 1;
    struct stat st;
    return stat(item, &st) == 0 && S_ISDIR(st.st_mode);
}

static int ext_ok(const char *name, const char *const *exts)
{
    size_t n = strlen(name);
    for (int i = 0; exts && exts[i]; i++) {
        size_t k = strlen(exts[i]);
        if (n <= k) continue;
        int eq = 1;
        for (size_t j = 0; j < k && eq; j++) {
            char a = name[n - k + j], b = exts[i][j];
            if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
            if (b >= 'A' && b <= 'Z') b = (char)(b - 'A' + 'a');
            eq = a == b;
        }
        if (eq) return 1;
    }
    return 0;
}

static int cmp_str(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

void sp_glob_free(char **list, int count)
{
    for (int i = 0; list && i < count; i++) free(list[i]);
    free(list);
}

int sp_glob_files(const char *pattern, const char *const *exts, char ***out, int *count, sp_err *err)
{
    *out = NULL;
    *count = 0;
    char dir[PATH_MAX];
    const char *pat = NULL; /* NULL: every file of dir */
    size_t n = strlen(pattern);
    if (n >= sizeof dir) return sp_err_input(err, "path too long: %s", pattern);
    if (!sp_path_is_pattern(pattern)) {
        char **one = malloc(sizeof *one);
        if (!one || !(one[0] = malloc(n + 1))) { free(one); return sp_err_set(err, "out of memory"); }
        memcpy(one[0], pattern, n + 1);
        *out = one;
        *count = 1;
        return 0;
    }
    const char *slash = strrchr(pattern, '/');
    if (slash && !slash[1]) { /* "folder/" */
        memcpy(dir, pattern, n);
        dir[n > 1 ? n - 1 : n] = '\0';
    } else if (slash && has_wildcard(slash + 1)) {
        size_t dn = (size_t)(slash - pattern);
        memcpy(dir, pattern, dn ? dn : 1);
        dir[dn ? dn : 1] = '\0';
        pat = slash + 1;
    } else if (!slash && has_wildcard(pattern)) {
        snprintf(dir, sizeof dir, ".");
        pat = pattern;
    } else {
        memcpy(dir, pattern, n + 1);
    }
    DIR *d = opendir(dir);
    if (!d) return sp_err_input(err, "cannot read folder %s (of %s)", dir, pattern);
    char **list = NULL;
    int cnt = 0, cap = 0, rc = 0;
    struct dirent *de;
    while ((de = readdir(d))) {
        const char *name = de->d_name;
        if (name[0] == '.') continue;
        if (pat && fnmatch(pat, name, FNM_PERIOD)) continue;
        if (!ext_ok(name, exts)) continue;
        char full[PATH_MAX];
        int sep = dir[strlen(dir) - 1] != '/';
        if (snprintf(full, sizeof full, "%s%s%s", dir, sep ? "/" : "", name) >= (int)sizeof full) continue;
        struct stat st;
        if (stat(full, &st) || !S_ISREG(st.st_mode)) continue;
        if (cnt == cap) {
            int nc = cap ? 2 * cap : 16;
            char **nl = realloc(list, sizeof *nl * (size_t)nc);
            if (!nl) { rc = sp_err_set(err, "out of memory"); break; }
            list = nl;
            cap = nc;
        }
        size_t fl = strlen(full);
        if (!(list[cnt] = malloc(fl + 1))) { rc = sp_err_set(err, "out of memory"); break; }
        memcpy(list[cnt++], full, fl + 1);
    }
    closedir(d);
    if (rc) { sp_glob_free(list, cnt); return -1; }
    if (cnt > 1) qsort(list, (size_t)cnt, sizeof *list, cmp_str);
    *out = list;
    *count = cnt;
    return 0;
}
