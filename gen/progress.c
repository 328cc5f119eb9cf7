/* progress: terminal progress line; see progress.h. */
#include "progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

double progress_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void progress_start(progress *p, const char *what, int64_t total)
{
    p->total = total;
    p->done = p->skipped = 0;
    p->t0 = progress_now();
    p->last_draw = 0;
    p->tty = isatty(STDERR_FILENO);
    p->what = what;
}

static void fmt_time(char *b, size_t n, double s)
{
    if (s < 0 || s > 1e8) { snprintf(b, n, "?"); return; }
    int t = (int)(s + 0.5);
    if (t >= 3600) snprintf(b, n, "%dh%02dm", t / 3600, (t / 60) % 60);
    else snprintf(b, n, "%dm%02ds", t / 60, t % 60);
}

void progress_step(progress *p, int skipped)
{
    p->done++;
    if (skipped) p->skipped++;
    if (!p->tty) return;
    double now = progress_now();
    if (now - p->last_draw < 0.25 && p->done < p->total) return;
    p->last_draw = now;
    double el = now - p->t0;
    int64_t made = p->done - p->skipped;
    double rate = el > 0 ? (double)made / el : 0; /* per second, of newly made samples */
    char left[32];
    fmt_time(left, sizeof left, rate > 0 ? (double)(p->total - p->done) / rate : -1);
    fprintf(stderr, "\r%s %lld/%lld  %.1f img/min  %s left   ", p->what, (long long)p->done,
            (long long)p->total, rate * 60.0, left);
    fflush(stderr);
}

void progress_finish(progress *p)
{
    double el = progress_now() - p->t0;
    int64_t made = p->done - p->skipped;
    if (p->tty) fputc('\n', stderr);
    fprintf(stderr, "%s: %lld samples (%lld new, %lld already done) in %.1f s", p->what,
            (long long)p->done, (long long)made, (long long)p->skipped, el);
    if (made > 0) fprintf(stderr, ", %.3f s/sample, %.0f img/h", el / (double)made, 3600.0 * (double)made / el);
    fputc('\n', stderr);
}
