/* tarw: ustar writer; see tarw.h. Every write and the close are checked; the shard is
 * committed through sp_file_commit (fsync, rename, folder fsync). */
#include "tarw.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"

struct tarw {
    FILE *f;
    char tmp[4096], path[4096];
};

tarw *tarw_open(const char *path, sp_err *err)
{
    tarw *t = calloc(1, sizeof *t);
    if (!t) { sp_err_set(err, "%s: out of memory", path); return NULL; }
    snprintf(t->path, sizeof t->path, "%s", path);
    if (sp_file_tmp_name(path, t->tmp, sizeof t->tmp, err)) { free(t); return NULL; }
    t->f = fopen(t->tmp, "wb");
    if (!t->f) {
        sp_err_set(err, "%s: cannot create: %s", t->tmp, strerror(errno));
        free(t);
        return NULL;
    }
    return t;
}

static void octal(char *dst, size_t width, unsigned long long v)
{
    /* width includes the terminating NUL */
    snprintf(dst, width, "%0*llo", (int)(width - 1), v);
}

int tarw_add(tarw *t, const char *name, const void *data, size_t len, sp_err *err)
{
    unsigned char h[512];
    memset(h, 0, sizeof h);
    if (strlen(name) >= 100) return sp_err_set(err, "%s: tar member name too long", name);
    memcpy(h, name, strlen(name));
    octal((char *)h + 100, 8, 0644);
    octal((char *)h + 108, 8, 0);
    octal((char *)h + 116, 8, 0);
    octal((char *)h + 124, 12, (unsigned long long)len);
    octal((char *)h + 136, 12, 0);
    memset(h + 148, ' ', 8);
    h[156] = '0';
    memcpy(h + 257, "ustar", 6);
    memcpy(h + 263, "00", 2);
    unsigned sum = 0;
    for (int i = 0; i < 512; i++) sum += h[i];
    snprintf((char *)h + 148, 8, "%06o", sum);
    h[155] = ' ';
    static const unsigned char zeros[512];
    size_t pad = (512 - len % 512) % 512;
    if (fwrite(h, 1, 512, t->f) != 512 || (len && fwrite(data, 1, len, t->f) != len) ||
        (pad && fwrite(zeros, 1, pad, t->f) != pad))
        return sp_err_set(err, "%s: write failed: %s", t->path, strerror(errno));
    return 0;
}

int tarw_close(tarw *t, sp_err *err)
{
    errno = 0;
    static const unsigned char zeros[1024];
    int bad = fwrite(zeros, 1, sizeof zeros, t->f) != sizeof zeros;
    bad |= fflush(t->f) != 0;
    bad |= ferror(t->f) != 0;
    int e = errno;
    bad |= fclose(t->f) != 0;
    if (bad && !e) e = errno;
    int rc = 0;
    if (bad) {
        remove(t->tmp);
        rc = sp_err_set(err, "%s: write failed: %s", t->path, strerror(e ? e : EIO));
    } else {
        rc = sp_file_commit(t->tmp, t->path, err);
    }
    free(t);
    return rc;
}

void tarw_abort(tarw *t)
{
    fclose(t->f);
    remove(t->tmp);
    free(t);
}

static unsigned long long parse_octal(const unsigned char *p, size_t n)
{
    unsigned long long v = 0;
    for (size_t i = 0; i < n && p[i]; i++) {
        if (p[i] == ' ') continue;
        if (p[i] < '0' || p[i] > '7') return ~0ull;
        v = v * 8 + (unsigned long long)(p[i] - '0');
    }
    return v;
}

int tarw_read_each(const char *path, int (*fn)(void *user, const char *name, const void *data,
                                                size_t len, sp_err *err),
                   void *user, sp_err *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) return sp_err_input(err, "%s: cannot open: %s", path, strerror(errno));
    unsigned char h[512];
    char *buf = NULL;
    int rc = 0;
    for (;;) {
        if (fread(h, 1, 512, f) != 512) { rc = sp_err_input(err, "%s: truncated tar (no end blocks)", path); break; }
        int zero = 1;
        for (int i = 0; i < 512 && zero; i++) zero = h[i] == 0;
        if (zero) break; /* end of archive */
        unsigned long long len = parse_octal(h + 124, 12);
        if (len == ~0ull || len > (1ull << 34)) { rc = sp_err_input(err, "%s: malformed tar header", path); break; }
        char name[101];
        memcpy(name, h, 100);
        name[100] = 0;
        size_t padded = (size_t)((len + 511) / 512 * 512);
        char *nb = realloc(buf, padded ? padded : 1);
        if (!nb) { rc = sp_err_set(err, "%s: out of memory", path); break; }
        buf = nb;
        if (padded && fread(buf, 1, padded, f) != padded) { rc = sp_err_input(err, "%s: truncated tar member %s", path, name); break; }
        if (h[156] == '0' || h[156] == 0) {
            rc = fn(user, name, buf, (size_t)len, err);
            if (rc) break;
        }
    }
    free(buf);
    fclose(f);
    return rc;
}
