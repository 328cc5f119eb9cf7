/* cluster: shard locks, shard progress files and `status`; see cluster.h.
 *
 * The lock file's text is "host=NAME\nkey=HOSTKEY\npid=PID\nsince=EPOCH\ntoken=HEX\n". It is
 * created with sp_file_create_exclusive (link of a synced temporary: atomic on NFS). A stale
 * lock is broken by renaming it to a name of this process (of two breakers only one rename
 * succeeds), checking that what was renamed is the stale lock that was judged (not a fresh one
 * a third process made in between: that one is linked back), and removing it. */
#define _GNU_SOURCE /* utimes */
#include "cluster.h"

#include <cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include "records.h"
#include "sp_file.h"
#include "jw.h"

struct cl_lock {
    char path[4096];
    char text[512];
    pthread_t beat;
    int beating;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int stop;
};

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_REALTIME, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The value of "name=" in a lock's text, into buf ("" when absent). */
static void lock_field(const char *text, const char *name, char *buf, size_t n)
{
    size_t l = strlen(name);
    buf[0] = 0;
    for (const char *p = text; p && *p; p = strchr(p, '\n'), p = p ? p + 1 : NULL) {
        if (!strncmp(p, name, l) && p[l] == '=') {
            const char *v = p + l + 1, *e = strchr(v, '\n');
            size_t vl = e ? (size_t)(e - v) : strlen(v);
            if (vl >= n) vl = n - 1;
            memcpy(buf, v, vl);
            buf[vl] = 0;
            return;
        }
    }
}

/* 1 if the lock with this text and mtime is stale: its owner ran here and is gone, or it was
 * not refreshed for CL_LOCK_STALE_S. */
static int lock_stale(const char *text, double mtime)
{
    char key[32], pid[32];
    lock_field(text, "key", key, sizeof key);
    lock_field(text, "pid", pid, sizeof pid);
    if (now_s() - mtime > CL_LOCK_STALE_S) return 1;
    char mine[16];
    snprintf(mine, sizeof mine, "%08x", sp_file_host_key());
    long p = strtol(pid, NULL, 10);
    if (!strcmp(key, mine) && p > 0 && kill((pid_t)p, 0) != 0 && errno == ESRCH) return 1;
    return 0;
}

static void *beat_main(void *arg)
{
    cl_lock *l = arg;
    pthread_mutex_lock(&l->mu);
    while (!l->stop) {
        struct timespec t;
        clock_gettime(CLOCK_REALTIME, &t);
        t.tv_sec += CL_LOCK_BEAT_S;
        pthread_cond_timedwait(&l->cv, &l->mu, &t);
        if (!l->stop) utimes(l->path, NULL); /* the server's clock on NFS */
    }
    pthread_mutex_unlock(&l->mu);
    return NULL;
}

int cl_lock_take(const char *dir, int k, int n, cl_lock **out, sp_err *err)
{
    *out = NULL;
    cl_lock *l = calloc(1, sizeof *l);
    if (!l) return sp_err_set(err, "out of memory");
    char ldir[4096];
    sp_pathf(ldir, sizeof ldir, "%s/locks", dir);
    if (sp_mkdirs(ldir, err)) { free(l); return -1; }
    sp_pathf(l->path, sizeof l->path, "%s/shard-%d-of-%d.lock", ldir, k, n);
    char host[256] = "?";
    if (gethostname(host, sizeof host - 1)) snprintf(host, sizeof host, "?");
    host[sizeof host - 1] = 0;
    char tok[64];
    if (sp_file_tmp_name("x", tok, sizeof tok, err)) { free(l); return -1; } /* a unique token */
    snprintf(l->text, sizeof l->text, "host=%s\nkey=%08x\npid=%ld\nsince=%lld\ntoken=%s\n", host,
             sp_file_host_key(), (long)getpid(), (long long)now_s(), strrchr(tok, '.') + 1);
    for (int attempt = 0; attempt < 8; attempt++) {
        int rc = sp_file_create_exclusive(l->path, l->text, strlen(l->text), err);
        if (rc < 0) { free(l); return -1; }
        if (rc == 0) {
            pthread_mutex_init(&l->mu, NULL);
            pthread_cond_init(&l->cv, NULL);
            l->beating = pthread_create(&l->beat, NULL, beat_main, l) == 0;
            *out = l;
            return 0;
        }
        char *old = NULL;
        sp_err e;
        struct stat st;
        if (stat(l->path, &st) != 0 || sp_file_read_all(l->path, &old, NULL, &e)) {
            free(old);
            continue; /* gone in between: try again */
        }
        if (!lock_stale(old, (double)st.st_mtime)) {
            char oh[256], op[32], since[32];
            lock_field(old, "host", oh, sizeof oh);
            lock_field(old, "pid", op, sizeof op);
            lock_field(old, "since", since, sizeof since);
            time_t ts = (time_t)strtoll(since, NULL, 10);
            struct tm tm;
            char when[64] = "?";
            if (gmtime_r(&ts, &tm)) strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &tm);
            free(old);
            free(l);
            return sp_err_set(err, "%s: shard %d/%d is being made by process %s on host %s "
                              "(since %s); two processes must not run one shard (if that process "
                              "is gone, the lock expires %d min after its last refresh, or remove "
                              "the file)", ldir, k, n, op, oh, when, CL_LOCK_STALE_S / 60);
        }
        /* stale: move it aside under a name of ours, check it is what we judged, remove it */
        char aside[4200];
        sp_pathf(aside, sizeof aside, "%s.broken.%s", l->path, strrchr(tok, '.') + 1);
        if (rename(l->path, aside) == 0) {
            char *moved = NULL;
            if (sp_file_read_all(aside, &moved, NULL, &e) == 0 && strcmp(moved, old) != 0) {
                if (link(aside, l->path) != 0) { /* a fresh lock: give it back */ }
            } else {
                fprintf(stderr, "sphear-gen: removed the stale lock %s (%.*s)\n", l->path,
                        (int)strcspn(old, "\n"), old);
            }
            free(moved);
            remove(aside);
        }
        free(old);
    }
    sp_err_set(err, "%s: cannot take the shard lock (it keeps changing)", l->path);
    free(l);
    return -1;
}

void cl_lock_release(cl_lock *l)
{
    if (!l) return;
    if (l->beating) {
        pthread_mutex_lock(&l->mu);
        l->stop = 1;
        pthread_cond_signal(&l->cv);
        pthread_mutex_unlock(&l->mu);
        pthread_join(l->beat, NULL);
    }
    char *t = NULL;
    sp_err e;
    if (sp_file_read_all(l->path, &t, NULL, &e) == 0 && !strcmp(t, l->text)) remove(l->path);
    free(t);
    pthread_mutex_destroy(&l->mu);
    pthread_cond_destroy(&l->cv);
    free(l);
}

/* ---- progress files ------------------------------------------------------------------- */

static void progress_path(const char *dir, int k, int n, char *buf, size_t len)
{
    sp_pathf(buf, len, "%s/status/shard-%d-of-%d.json", dir, k, n);
}

static cJSON *read_json(const char *path)
{
    char *t = NULL;
    sp_err e;
    if (sp_file_read_all(path, &t, NULL, &e)) return NULL;
    cJSON *j = cJSON_Parse(t);
    free(t);
    return j;
}

static double num(const cJSON *j, const char *k, double dflt)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, k);
    return cJSON_IsNumber(v) ? v->valuedouble : dflt;
}

static const char *str(const cJSON *j, const char *k)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(j, k);
    return cJSON_IsString(v) ? v->valuestring : "";
}

int cl_progress_read_runs(const char *dir, int k, int n, int64_t *runs)
{
    char p[4200];
    progress_path(dir, k, n, p, sizeof p);
    cJSON *j = read_json(p);
    *runs = j ? (int64_t)num(j, "runs", 0) : 0;
    cJSON_Delete(j);
    return j ? 0 : -1;
}

int cl_progress_write(const char *dir, const cl_progress *p, sp_err *err)
{
    char path[4200], host[256] = "?";
    sp_pathf(path, sizeof path, "%s/status", dir);
    if (sp_mkdirs(path, err)) return -1;
    if (gethostname(host, sizeof host - 1)) snprintf(host, sizeof host, "?");
    host[sizeof host - 1] = 0;
    jw w;
    jw_init(&w);
    jw_obj_begin(&w);
    jw_key(&w, "shard");
    jw_int(&w, p->k);
    jw_key(&w, "of");
    jw_int(&w, p->n);
    jw_key(&w, "count");
    jw_int(&w, p->count);
    jw_key(&w, "todo");
    jw_int(&w, p->todo);
    jw_key(&w, "done");
    jw_int(&w, p->done);
    jw_key(&w, "made");
    jw_int(&w, p->made);
    jw_key(&w, "runs");
    jw_int(&w, p->runs);
    jw_key(&w, "state");
    jw_str(&w, p->state);
    jw_key(&w, "host");
    jw_str(&w, host);
    jw_key(&w, "pid");
    jw_int(&w, (int64_t)getpid());
    jw_key(&w, "started");
    jw_num(&w, p->started, 1);
    jw_key(&w, "updated");
    jw_num(&w, p->updated, 1);
    if (p->error[0]) {
        jw_key(&w, "error");
        jw_str(&w, p->error);
    }
    jw_key(&w, "command");
    jw_str(&w, p->command);
    jw_key(&w, "recipe");
    jw_str(&w, p->recipe);
    jw_obj_end(&w);
    jw_newline(&w);
    progress_path(dir, p->k, p->n, path, sizeof path);
    int rc = jw_ok(&w) ? sp_file_write_atomic(path, w.buf, w.len, err) : sp_err_set(err, "out of memory");
    jw_free(&w);
    return rc;
}

/* The status files of dir, parsed, in name order; *out malloc'd array of cJSON (caller frees
 * each and the array). */
static int status_files(const char *dir, cJSON ***out, size_t *n)
{
    char d[4200];
    sp_pathf(d, sizeof d, "%s/status", dir);
    *out = NULL;
    *n = 0;
    DIR *dh = opendir(d);
    if (!dh) return 0;
    struct dirent *e;
    size_t cap = 0;
    while ((e = readdir(dh))) {
        int k, nn, used = 0;
        if (sscanf(e->d_name, "shard-%d-of-%d.json%n", &k, &nn, &used) != 2 || e->d_name[used]) continue;
        char p[4500];
        sp_pathf(p, sizeof p, "%s/%s", d, e->d_name);
        cJSON *j = read_json(p);
        if (!j) continue;
        if (*n == cap) {
            cap = cap ? cap * 2 : 16;
            cJSON **nv = realloc(*out, cap * sizeof *nv);
            if (!nv) { cJSON_Delete(j); break; }
            *out = nv;
        }
        (*out)[(*n)++] = j;
    }
    closedir(dh);
    /* by shard count, then shard index */
    for (size_t i = 1; i < *n; i++)
        for (size_t j = i; j > 0; j--) {
            cJSON *a = (*out)[j - 1], *b = (*out)[j];
            double ka = num(a, "of", 0) * 1e9 + num(a, "shard", 0), kb = num(b, "of", 0) * 1e9 + num(b, "shard", 0);
            if (ka <= kb) break;
            (*out)[j - 1] = b;
            (*out)[j] = a;
        }
    return 0;
}

static void free_status(cJSON **s, size_t n)
{
    for (size_t i = 0; i < n; i++) cJSON_Delete(s[i]);
    free(s);
}

int cl_recorded_count(const char *dir, int64_t *count, sp_err *err)
{
    cJSON **s;
    size_t n;
    status_files(dir, &s, &n);
    int found = 0;
    for (size_t i = 0; i < n; i++) {
        int64_t c = (int64_t)num(s[i], "count", -1);
        if (c < 1) continue;
        if (found && c != *count) {
            free_status(s, n);
            return sp_err_input(err, "%s/status: the shards were run with different -n (%lld and "
                                "%lld); run every shard with one -n", dir, (long long)*count,
                                (long long)c);
        }
        *count = c;
        found = 1;
    }
    free_status(s, n);
    return found;
}

int cl_resume_command(const char *dir, int64_t u, char *buf, size_t n)
{
    cJSON **s;
    size_t ns;
    status_files(dir, &s, &ns);
    int rc = -1;
    for (size_t i = ns; i-- > 0 && rc;) { /* the finest sharding first */
        int64_t of = (int64_t)num(s[i], "of", 0), k = (int64_t)num(s[i], "shard", -1);
        if (of >= 1 && u % of == k && *str(s[i], "command")) {
            snprintf(buf, n, "%s", str(s[i], "command"));
            rc = 0;
        }
    }
    free_status(s, ns);
    return rc;
}

int cl_recorded_recipe(const char *dir, char *buf, size_t n)
{
    cJSON **s;
    size_t ns;
    status_files(dir, &s, &ns);
    int rc = -1;
    for (size_t i = 0; i < ns && rc; i++)
        if (*str(s[i], "recipe")) {
            snprintf(buf, n, "%s", str(s[i], "recipe"));
            rc = 0;
        }
    free_status(s, ns);
    return rc;
}

/* ---- status --------------------------------------------------------------------------- */

static void fmt_dur(char *b, size_t n, double s)
{
    if (s < 0) snprintf(b, n, "?");
    else if (s < 90) snprintf(b, n, "%.0f s", s);
    else if (s < 5400) snprintf(b, n, "%.0f min", s / 60);
    else if (s < 172800) snprintf(b, n, "%.1f h", s / 3600);
    else snprintf(b, n, "%.1f days", s / 86400);
}

/* What the lock of shard k/n says now: 1 held by a live process, 0 none or stale. */
static int lock_live(const char *dir, int k, int n)
{
    char p[4200];
    sp_pathf(p, sizeof p, "%s/locks/shard-%d-of-%d.lock", dir, k, n);
    struct stat st;
    char *t = NULL;
    sp_err e;
    if (stat(p, &st) != 0 || sp_file_read_all(p, &t, NULL, &e)) return 0;
    int live = !lock_stale(t, (double)st.st_mtime);
    free(t);
    return live;
}

int cl_status_print(const char *dir, FILE *f, sp_err *err)
{
    char lockp[4200];
    sp_pathf(lockp, sizeof lockp, "%s/recipe.lock.toml", dir);
    if (!sp_path_exists(lockp))
        return sp_err_input(err, "%s: no dataset here (no recipe.lock.toml)", dir);
    int64_t *idx = NULL;
    size_t nrec = 0;
    if (rec_list(dir, &idx, &nrec, err)) return -1;
    cJSON **s;
    size_t ns;
    status_files(dir, &s, &ns);
    int64_t count = -1;
    sp_err ce;
    if (cl_recorded_count(dir, &count, &ce) <= 0) count = -1;
    int64_t done = 0;
    for (size_t i = 0; i < nrec; i++) done += count < 0 || idx[i] < count;
    double now = now_s(), rate = 0;
    int running = 0, failed = 0, stopped = 0;
    int64_t left_running = 0;
    if (count > 0)
        fprintf(f, "%s: %lld of %lld samples done (%.1f %%)\n", dir, (long long)done,
                (long long)count, 100.0 * (double)done / (double)count);
    else
        fprintf(f, "%s: %lld samples done (no shard recorded its -n yet)\n", dir, (long long)done);
    if (ns) fprintf(f, "\n  shard      state      done/todo   made  runs  rate/h   host:pid        updated\n");
    for (size_t i = 0; i < ns; i++) {
        cJSON *j = s[i];
        int k = (int)num(j, "shard", 0), n = (int)num(j, "of", 1);
        const char *state = str(j, "state");
        char shown[16];
        snprintf(shown, sizeof shown, "%s", state);
        double started = num(j, "started", now), updated = num(j, "updated", now);
        int64_t made = (int64_t)num(j, "made", 0), todo = (int64_t)num(j, "todo", 0);
        int64_t sdone = (int64_t)num(j, "done", 0);
        double r = updated > started && made > 0 ? (double)made / (updated - started) * 3600 : 0;
        if (!strcmp(state, "running")) {
            if (lock_live(dir, k, n)) {
                running++;
                rate += r;
                left_running += todo - sdone;
            } else {
                snprintf(shown, sizeof shown, "stopped");
                stopped++;
            }
        } else if (!strcmp(state, "failed")) {
            failed++;
        }
        char ago[32];
        fmt_dur(ago, sizeof ago, now - updated);
        fprintf(f, "  %4d/%-4d  %-9s %6lld/%-6lld %5lld %5lld %7.1f   %s:%lld  %s ago\n", k, n,
                shown, (long long)sdone, (long long)todo, (long long)made,
                (long long)num(j, "runs", 1), r, str(j, "host"), (long long)num(j, "pid", 0), ago);
        if (*str(j, "error")) fprintf(f, "             error: %s\n", str(j, "error"));
    }
    fprintf(f, "\n");
    if (running) {
        char tl[32];
        fmt_dur(tl, sizeof tl, rate > 0 ? (double)left_running / rate * 3600 : -1);
        fprintf(f, "%d shard%s running at %.1f samples/h in all; their remaining %lld samples in "
                "about %s\n", running, running == 1 ? "" : "s", rate, (long long)left_running, tl);
    }
    if (failed || stopped)
        fprintf(f, "failures: %d shard%s failed, %d stopped without finishing (killed, or its node "
                "died); run them again (the command is in status/shard-K-of-N.json) and they "
                "resume\n", failed, failed == 1 ? "" : "s", stopped);
    else
        fprintf(f, "failures: none\n");
    if (count > 0 && done >= count)
        fprintf(f, "complete: run 'sphear-gen finalize %s' (if not done yet) for manifest.jsonl, "
                "splits and exports\n", dir);
    free(idx);
    free_status(s, ns);
    return 0;
}
