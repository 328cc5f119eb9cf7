/* sp_file: durable atomic writes (temporary name, checked writes, fsync, rename, fsync of the
 * folder), exclusive creation, stale-temporary cleanup, gzip-aware reads; see sp_file.h. */
#include "sp_file.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

/* ---- temporary names --------------------------------------------------------------------
 *
 * "<path>.tmp.<host>.<pid>.<token>": <host> is 8 hex digits hashed from the host name, the boot
 * id and the PID namespace, so a process can tell its own machine's (and namespace's) temps from
 * those of other hosts sharing the folder (NFS) or of other PID namespaces on this host, whose
 * pids mean nothing here. <token> is random per name, so two writers never collide. */

static pthread_once_t host_once = PTHREAD_ONCE_INIT;
static uint32_t host_key, token_base;
static _Atomic uint32_t token_count;

static uint32_t fnv1a(uint32_t h, const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++) h = (h ^ (uint8_t)s[i]) * 16777619u;
    return h;
}

static void host_init(void)
{
    char buf[512];
    uint32_t h = 2166136261u;
    if (gethostname(buf, sizeof buf - 1) == 0) {
        buf[sizeof buf - 1] = 0;
        h = fnv1a(h, buf, strlen(buf));
    }
    FILE *f = fopen("/proc/sys/kernel/random/boot_id", "rb");
    if (f) {
        size_t n = fread(buf, 1, 64, f);
        fclose(f);
        h = fnv1a(h, buf, n);
    }
    ssize_t n = readlink("/proc/self/ns/pid", buf, sizeof buf);
    if (n > 0) h = fnv1a(h, buf, (size_t)n);
    host_key = h;
    f = fopen("/dev/urandom", "rb");
    if (!f || fread(&token_base, sizeof token_base, 1, f) != 1)
        token_base = (uint32_t)time(NULL) * 2654435761u ^ (uint32_t)getpid();
    if (f) fclose(f);
}

int sp_file_tmp_name(const char *path, char *buf, size_t bufsize, sp_err *err)
{
    pthread_once(&host_once, host_init);
    uint32_t tok = (token_base + token_count++) * 2654435761u;
    int n = snprintf(buf, bufsize, "%s.tmp.%08x.%ld.%08x", path, host_key, (long)getpid(), tok);
    if (n < 0 || (size_t)n >= bufsize) return sp_err_set(err, "%s: path too long", path);
    return 0;
}

unsigned sp_file_host_key(void)
{
    pthread_once(&host_once, host_init);
    return host_key;
}

/* 0 if parsed: a name of our format with its host key and pid. */
static int tmp_parse(const char *name, uint32_t *host, long *pid)
{
    const char *t = strstr(name, ".tmp.");
    if (!t) return -1;
    char *end;
    unsigned long h = strtoul(t + 5, &end, 16);
    if (end != t + 13 || *end != '.') return -1;
    long p = strtol(end + 1, &end, 10);
    if (*end != '.' || p <= 0) return -1;
    *host = (uint32_t)h;
    *pid = p;
    return 0;
}

int sp_file_remove_stale_temps(const char *dir)
{
    pthread_once(&host_once, host_init);
    DIR *dh = opendir(dir);
    if (!dh) return 0;
    int removed = 0;
    time_t now = time(NULL);
    struct dirent *e;
    while ((e = readdir(dh))) {
        if (!strstr(e->d_name, ".tmp.")) continue;
        char f[8192];
        if (sp_pathf(f, sizeof f, "%s/%s", dir, e->d_name)) continue;
        struct stat st;
        if (lstat(f, &st) != 0 || !S_ISREG(st.st_mode)) continue;
        uint32_t host;
        long pid;
        int stale;
        if (tmp_parse(e->d_name, &host, &pid) == 0 && host == host_key)
            stale = kill((pid_t)pid, 0) != 0 && errno == ESRCH;
        else /* another host, another PID namespace, or an unknown name: only by age */
            stale = now - st.st_mtime > SP_FILE_STALE_AGE_S;
        if (stale && remove(f) == 0) removed++;
    }
    closedir(dh);
    return removed;
}

/* ---- durable commit -------------------------------------------------------------------- */

/* fsync of the folder holding path, so a rename (or link) in it survives a power loss. */
static int sync_dir_of(const char *path, sp_err *err)
{
    char d[4096];
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(d, sizeof d, ".");
    else if (slash == path) snprintf(d, sizeof d, "/");
    else if (sp_pathf(d, sizeof d, "%.*s", (int)(slash - path), path)) return sp_err_set(err, "%s: path too long", path);
    int fd = open(d, O_RDONLY | O_DIRECTORY);
    if (fd < 0) return sp_err_set(err, "%s: cannot open folder to sync: %s", d, strerror(errno));
    int rc = fsync(fd);
    int e = errno;
    close(fd);
    /* Some file systems cannot sync a directory (EINVAL): nothing more can be done there. */
    if (rc != 0 && e != EINVAL) return sp_err_set(err, "%s: cannot sync folder: %s", d, strerror(e));
    return 0;
}

static int sync_file(const char *tmp, const char *path, sp_err *err)
{
    int fd = open(tmp, O_RDONLY);
    if (fd < 0) return sp_err_set(err, "%s: cannot reopen temporary file: %s", path, strerror(errno));
    int rc = fsync(fd);
    int e = errno;
    close(fd);
    if (rc != 0) return sp_err_set(err, "%s: cannot sync to disk: %s", path, strerror(e));
    return 0;
}

int sp_file_commit(const char *tmp, const char *path, sp_err *err)
{
    if (sync_file(tmp, path, err)) {
        remove(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return sp_err_set(err, "%s: cannot rename from temporary file: %s", path, strerror(e));
    }
    return sync_dir_of(path, err);
}

void sp_file_abort(const char *tmp) { remove(tmp); }

/* Writes data to a fresh temporary sibling of path, every call checked; name in tmp. */
static int write_tmp(const char *path, const void *data, size_t len, char *tmp, size_t tmpsize,
                     sp_err *err)
{
    if (sp_file_tmp_name(path, tmp, tmpsize, err)) return -1;
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) return sp_err_set(err, "%s: cannot create: %s", tmp, strerror(errno));
    const char *p = data;
    size_t left = len;
    int e = 0;
    while (left > 0) {
        ssize_t w = write(fd, p, left);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) { e = w < 0 ? errno : ENOSPC; break; }
        p += w;
        left -= (size_t)w;
    }
    if (!e && fsync(fd) != 0) e = errno;
    if (close(fd) != 0 && !e) e = errno;
    if (e) {
        remove(tmp);
        return sp_err_set(err, "%s: write failed after %zu of %zu bytes: %s", path, len - left,
                          len, strerror(e));
    }
    return 0;
}

int sp_file_write_atomic(const char *path, const void *data, size_t len, sp_err *err)
{
    char tmp[4096];
    if (write_tmp(path, data, len, tmp, sizeof tmp, err)) return -1;
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return sp_err_set(err, "%s: cannot rename from temporary file: %s", path, strerror(e));
    }
    return sync_dir_of(path, err);
}

int sp_file_create_exclusive(const char *path, const void *data, size_t len, sp_err *err)
{
    char tmp[4096];
    if (write_tmp(path, data, len, tmp, sizeof tmp, err)) return -1;
    /* link() fails with EEXIST when path exists, atomically, also on NFS; the file it makes
     * is already complete and synced. */
    int rc = link(tmp, path);
    int e = errno;
    remove(tmp);
    if (rc != 0) {
        if (e == EEXIST) return 1;
        return sp_err_set(err, "%s: cannot create: %s", path, strerror(e));
    }
    return sync_dir_of(path, err) ? -1 : 0;
}

int sp_file_read_all(const char *path, char **out, size_t *len, sp_err *err)
{
    *out = NULL;
    if (len) *len = 0;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        return sp_err_input(err, "%s: is a folder, expected a file", path);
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
    /* gzread returns what it has at a premature end; gzclose says whether the stream ended. */
    if (gzclose(g) != Z_OK) {
        free(buf);
        return sp_err_set(err, "%s: truncated or corrupt gzip data (the compressed stream ends "
                          "early)", path);
    }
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

int sp_path_exists_file(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

int sp_pathf(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(buf, n, fmt, ap);
    va_end(ap);
    return (k < 0 || (size_t)k >= n) ? -1 : 0;
}
