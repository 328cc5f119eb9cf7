/* test_noise_threads: the noise tables are built once, safely, when several threads make the
 * first appearance call of the process at the same time (ap_noise_init with pthread_once).
 * Eight threads wait at a barrier, then each renders the same iris image - the process's first
 * use of the noise. Every image must equal the one rendered afterwards by the main thread.
 * Before the fix the tables were filled by whichever threads got there, unsynchronised: a data
 * race that the ThreadSanitizer build (tools/test.sh) reports on this test. */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ap.h"
#include "sp_test.h"

#define NT 8
#define W 64

static pthread_barrier_t g_start;
static ap_params g_p;

typedef struct job {
    ap_image im;
    int rc;
} job;

static void *run(void *arg)
{
    job *j = arg;
    sp_err err = {{0}, SP_ERR_RUNTIME};
    pthread_barrier_wait(&g_start);
    j->rc = ap_iris_image(&g_p, 1234u, W, &j->im, &err);
    if (j->rc) fprintf(stderr, "ap_iris_image: %s\n", err.msg);
    return NULL;
}

int main(void)
{
    ap_params_default(&g_p);
    g_p.iris = AP_IRIS_HAZEL;
    REQUIRE(pthread_barrier_init(&g_start, NULL, NT) == 0, "barrier");
    pthread_t th[NT];
    job jobs[NT];
    memset(jobs, 0, sizeof jobs);
    for (int i = 0; i < NT; i++) REQUIRE(pthread_create(&th[i], NULL, run, &jobs[i]) == 0, "thread %d", i);
    for (int i = 0; i < NT; i++) pthread_join(th[i], NULL);
    pthread_barrier_destroy(&g_start);

    sp_err err = {{0}, SP_ERR_RUNTIME};
    ap_image ref;
    memset(&ref, 0, sizeof ref);
    REQUIRE(ap_iris_image(&g_p, 1234u, W, &ref, &err) == 0, "%s", err.msg);
    size_t n = (size_t)ref.w * (size_t)ref.h * (size_t)ref.channels;
    int same = 0;
    for (int i = 0; i < NT; i++) {
        CHECK(jobs[i].rc == 0, "thread %d failed", i);
        if (jobs[i].rc) continue;
        int eq = jobs[i].im.w == ref.w && jobs[i].im.h == ref.h && jobs[i].im.channels == ref.channels &&
                 memcmp(jobs[i].im.data, ref.data, n * sizeof(float)) == 0;
        CHECK(eq, "thread %d's image differs from the main thread's", i);
        same += eq;
        free(jobs[i].im.data);
    }
    /* the image is not trivially constant: the noise is in it */
    double lo = 1e30, hi = -1e30;
    for (size_t k = 0; k < n; k++) {
        if (ref.data[k] < lo) lo = ref.data[k];
        if (ref.data[k] > hi) hi = ref.data[k];
    }
    CHECK(hi - lo > 0.05, "iris image flat (%g..%g)", lo, hi);
    printf("%d of %d threads made the main thread's %dx%d iris image; values %.3f..%.3f\n", same, NT, ref.w, ref.h, lo, hi);
    free(ref.data);
    return sp_test_result();
}
