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
    pthread_mutex_init(&p->lock, NULL);
}

static void fmt_time(char *b, size_t n, double s)
{
    if (s < 0 || s > 1e8) { snprintf(b, n, "?"); return; }
    int t = (int)(s + 0.5);
    if (t >= 3600) snprintf(b, n, "%dh%02dm", t / 3600, (t / 60) % 60);
    else snprintf(b, n, "%dm%02ds", t / 60, t % 60);
}

/* Draws the line; within < 0: between samples. Caller holds p->lock. */
static void draw(progress *p, double now, double within)
{
    p->last_draw = now;
    double el = now - p->t0;
    int64_t made = p->done - p->skipped;
    double part = within > 0 ? within : 0;
    /* per second, of newly made samples (the one in progress counted by its fraction) */
    double rate = el > 0 ? ((double)made + part) / el : 0;
    char left[32];
    fmt_time(left, sizeof left, rate > 0 ? ((double)(p->total - p->done) - part) / rate : -1);
    if (within >= 0)
        fprintf(stderr, "\r%s %lld/%lld  sample %lld: %3.0f %%  %.1f img/min  %s left   ", p->what,
                (long long)p->done, (long long)p->total, (long long)p->done + 1, 100.0 * within,
                rate * 60.0, left);
    else
        fprintf(stderr, "\r%s %lld/%lld  %.1f img/min  %s left                ", p->what,
                (long long)p->done, (long long)p->total, rate * 60.0, left);
    fflush(stderr);
}

void progress_step(progress *p, int skipped)
{
    pthread_mutex_lock(&p->lock);
    p->done++;
    if (skipped) p->skipped++;
    double now = p->tty ? progress_now() : 0;
    if (p->tty && (now - p->last_draw >= 0.25 || p->done >= p->total)) draw(p, now, -1);
    pthread_mutex_unlock(&p->lock);
}

void progress_within(progress *p, double fraction)
{
    if (!p->tty) return;
    /* a render thread that finds the line being drawn skips this update */
    if (pthread_mutex_trylock(&p->lock) != 0) return;
    double now = progress_now();
    if (now - p->last_draw >= 0.25) draw(p, now, fraction);
    pthread_mutex_unlock(&p->lock);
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
    pthread_mutex_destroy(&p->lock);
}
