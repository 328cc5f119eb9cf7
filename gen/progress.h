/* progress: one status line for long runs.
 *
 * On a terminal (stderr is a tty) it redraws "done/total, images/min, time left" at most
 * a few times a second; in a log (not a tty) it stays quiet until the end summary, so logs
 * of a 60K-sample run are not flooded. */
#ifndef PROGRESS_H
#define PROGRESS_H

#include <stdint.h>

typedef struct progress {
    int64_t total, done, skipped;
    double t0, last_draw;
    int tty;
    const char *what;
} progress;

void progress_start(progress *p, const char *what, int64_t total);
void progress_step(progress *p, int skipped);    /* one sample finished (or was already done) */
void progress_finish(progress *p);               /* summary line, always printed */
double progress_now(void);                       /* monotonic seconds */

#endif
