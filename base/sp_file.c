/* sp_file: atomic writes via temporary name + rename, gzip-aware reads; see sp_file.h. */
#include "sp_file.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

int sp_file_tmp_name(const char *path, char *buf, size_t bufsize, sp_err *err)
{
    int n = snprintf(buf, bufsize, "%s.tmp.%ld", path, (long)getpid());
    if (n < 0 || (size_t)n >= bufsize) return sp_err_set(err, "%s: path too long", path);
    return 0;
}

int sp_file_commit(const char *tmp, const char *path, sp_err *err)
{
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return sp_err_set(err, "%s: cannot rename from temporary file: %s", path, strerror(e));
    }
    return 0;
}

void sp_file_abort(const char *tmp) { remove(tmp); }

int sp_file_write_atomic(const char *path, const void *data, size_t len, sp_err *err)
{
    char tmp[4096];
    if (sp_file_tmp_name(path, tmp, sizeof tmp, err)) return -1;
    FILE *f = fopen(tmp, "wb");
    if (!f) return sp_err_set(err, "%s: cannot create: %s", tmp, strerror(errno));
    size_t w = len ? fwrite(data, 1, len, f) : 0;
    int bad = (w != len) | (fflush(f) != 0);
    bad |= (fclose(f) != 0);
    if (bad) {
        remove(tmp);
        return sp_err_set(err, "%s: write failed (disk full?)", path);
    }
    return sp_file_commit(tmp, path, err);
}

int sp_file_read_all(const char *path, char **out, size_t *len, sp_err *err)
{
    *out = NULL;
    if (len) *len = 0;
    gzFile g = gzopen(path, "rb");
    if (!g) return sp_err_set(err, "%s: cannot open: %s", path, strerror(errno ? errno : ENOENT));
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    if (!buf) { gzclose(g); return sp_err_set(err, "%s: out of memory", path); }
    for (;;) {
        if (n == cap) {
            char *nb = realloc(buf, cap * 2 + 1);
            if (!nb) { free(buf); gzclose(g); return sp_err_set(err, "%s: out of memory", path); }
            buf = nb;
            cap *= 2;
        }
        int r = gzread(g, buf + n, (unsigned)(cap - n));
        if (r < 0) {
            int e;
            const char *m = gzerror(g, &e);
            sp_err_set(err, "%s: read error (corrupt gzip?): %s", path, m);
            free(buf);
            gzclose(g);
            return -1;
        }
        if (r == 0) break;
        n += (size_t)r;
    }
    gzclose(g);
    buf[n] = 0;
    *out = buf;
    if (len) *len = n;
    return 0;
}

int sp_mkdirs(const char *path, sp_err *err)
{
    char buf[4096];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof buf) return sp_err_set(err, "%s: bad directory path", path);
    memcpy(buf, path, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == 0) {
            char c = buf[i];
            buf[i] = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return sp_err_set(err, "%s: cannot create directory: %s", buf, strerror(errno));
            buf[i] = c;
        }
    }
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode))
        return sp_err_set(err, "%s: exists and is not a directory", path);
    return 0;
}

int sp_path_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

int sp_pathf(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(buf, n, fmt, ap);
    va_end(ap);
    return (k < 0 || (size_t)k >= n) ? -1 : 0;
}
