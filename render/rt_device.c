/* rt_device: the Embree device and a persistent thread pool.
 *
 * The pool's threads live as long as the device, so a dataset run pays thread start-up once,
 * not per image. A job is a count of items (image tiles) handed out by an atomic-style counter
 * under the pool mutex; which thread renders which tile does not matter for the result, since
 * every pixel's randomness is a function of (seed, pixel, sample) only. Every pool thread and
 * the caller set FTZ/DAZ before working (denormals are slow and never matter here). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rt_ftz.h"
#include "rt_internal.h"
#include "rt_sampler.h"

typedef struct worker_arg {
    rt_pool *pool;
    int index;
} worker_arg;

static void pool_work(rt_pool *p, int thread)
{
    for (;;) {
        pthread_mutex_lock(&p->mu);
        int item = p->next_item < p->nitems ? p->next_item++ : -1;
        pthread_mutex_unlock(&p->mu);
        if (item < 0) break;
        p->fn(p->ctx, item, thread);
    }
}

static void *worker_main(void *arg)
{
    worker_arg wa = *(worker_arg *)arg;
    free(arg);
    rt_pool *p = wa.pool;
    rt_set_ftz_daz();
    int seen = 0;
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->quit && p->generation == seen) pthread_cond_wait(&p->wake, &p->mu);
        if (p->quit) break;
        seen = p->generation;
        pthread_mutex_unlock(&p->mu);
        pool_work(p, wa.index);
        pthread_mutex_lock(&p->mu);
        if (--p->active == 0) pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

int rt_pool_init(rt_pool *p, int nthreads)
{
    memset(p, 0, sizeof *p);
    p->nthreads = nthreads;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->wake, NULL);
    pthread_cond_init(&p->done, NULL);
    if (nthreads > 1) {
        p->workers = calloc((size_t)(nthreads - 1), sizeof *p->workers);
        if (!p->workers) return -1;
    }
    for (int i = 0; i < nthreads - 1; i++) {
        worker_arg *wa = malloc(sizeof *wa);
        if (!wa) { p->nthreads = i + 1; return -1; }
        wa->pool = p;
        wa->index = i + 1;
        if (pthread_create(&p->workers[i], NULL, worker_main, wa) != 0) {
            free(wa);
            p->nthreads = i + 1;
            return -1;
        }
    }
    return 0;
}

void rt_pool_destroy(rt_pool *p)
{
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->mu);
    for (int i = 0; i < p->nthreads - 1; i++) pthread_join(p->workers[i], NULL);
    free(p->workers);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->wake);
    pthread_cond_destroy(&p->done);
}

void rt_pool_run(rt_pool *p, int nitems, rt_job_fn fn, void *ctx)
{
    rt_set_ftz_daz();
    pthread_mutex_lock(&p->mu);
    p->fn = fn;
    p->ctx = ctx;
    p->nitems = nitems;
    p->next_item = 0;
    p->active = p->nthreads - 1;
    p->generation++;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->mu);
    pool_work(p, 0);
    pthread_mutex_lock(&p->mu);
    while (p->active > 0) pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
}

rt_device *rt_device_new(int threads, sp_err *err)
{
    if (threads <= 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        threads = n > 0 ? (int)n : 1;
    }
    if (threads > 256) threads = 256;
    rt_sampler_init();
    rt_device *dev = calloc(1, sizeof *dev);
    if (!dev) { sp_err_set(err, "rt_device_new: out of memory"); return NULL; }
    char cfg[64];
    snprintf(cfg, sizeof cfg, "threads=%d,verbose=0", threads);
    dev->edev = rtcNewDevice(cfg);
    if (!dev->edev) {
        sp_err_set(err, "rt_device_new: rtcNewDevice(\"%s\") failed (error %d)", cfg,
                   (int)rtcGetDeviceError(NULL));
        free(dev);
        return NULL;
    }
    if (rt_pool_init(&dev->pool, threads) != 0) {
        sp_err_set(err, "rt_device_new: could not start %d threads", threads);
        rt_pool_destroy(&dev->pool);
        rtcReleaseDevice(dev->edev);
        free(dev);
        return NULL;
    }
    return dev;
}

void rt_device_free(rt_device *dev)
{
    if (!dev) return;
    rt_pool_destroy(&dev->pool);
    rtcReleaseDevice(dev->edev);
    free(dev);
}

int rt_device_threads(const rt_device *dev) { return dev->pool.nthreads; }
