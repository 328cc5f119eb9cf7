/* progress: one status line for long runs.
 *
 * On a terminal (stderr is a tty) it redraws "done/total, images/min, time left" at most
 * a few times a second; in a log (not a tty) it stays quiet until the end summary, so logs
 * of a 60K-sample run are not flooded. */
#ifndef PROGRESS_H
#define PROGRESS_H

#include <stdint.h>

#include <pthread.h>

typedef struct progress {
    int64_t total, done, skipped;
    double t0, last_draw;
    int tty;
    const char *what;
    pthread_mutex_t lock; /* progress_within may be called from render threads */
} progress;

void progress_start(progress *p, const char *what, int64_t total);
void progress_step(progress *p, int skipped);    /* one sample finished (or was already done) */
void progress_finish(progress *p);               /* summary line, always printed; ends p */
/* Progress inside the sample being made (fraction 0..1), on a terminal only: the line then
 * also shows "sample N: 45 %", so a sample of hours shows it is moving. Thread-safe. */
void progress_within(progress *p, double fraction);
double progress_now(void);                       /* monotonic seconds */

#endif
