/* rt_device: the Embree device and a persistent thread pool.
 *
 * The pool's threads live as long as the device, so a dataset run pays thread start-up once,
 * not per image. A job is a count of items (image tiles) handed out by an atomic-style counter
 * under the pool mutex; which thread renders which tile does not matter for the result, since
 * every pixel's randomness is a function of (seed, pixel, sample) only. Every pool thread and
 * the caller set FTZ/DAZ before working (denormals are slow and never matter here).
 *
 * Embree errors: the device's error callback (which Embree may call on any thread, its build
 * threads included) keeps the last code and message under a mutex; rt_device_error hands them
 * to the rt_ call that checks after its Embree work, which reports them in its sp_err. */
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

int rt_pool_test_fail_at = -1;

/* Stops and joins the first `started` workers and frees the pool's resources. */
static void pool_shutdown(rt_pool *p, int started)
{
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->mu);
    for (int i = 0; i < started; i++) pthread_join(p->workers[i], NULL);
    free(p->workers);
    p->workers = NULL;
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->wake);
    pthread_cond_destroy(&p->done);
}

int rt_pool_init(rt_pool *p, int nthreads)
{
    memset(p, 0, sizeof *p);
    p->nthreads = nthreads;
    int fail_at = rt_pool_test_fail_at;
    rt_pool_test_fail_at = -1;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->wake, NULL);
    pthread_cond_init(&p->done, NULL);
    if (nthreads > 1) {
        p->workers = fail_at == 0 ? NULL : calloc((size_t)(nthreads - 1), sizeof *p->workers);
        if (!p->workers) {
            pool_shutdown(p, 0);
            return -1;
        }
    }
    for (int i = 0; i < nthreads - 1; i++) {
        worker_arg *wa = i + 1 == fail_at ? NULL : malloc(sizeof *wa);
        if (!wa) {
            pool_shutdown(p, i);
            return -1;
        }
        wa->pool = p;
        wa->index = i + 1;
        if (pthread_create(&p->workers[i], NULL, worker_main, wa) != 0) {
            free(wa);
            pool_shutdown(p, i);
            return -1;
        }
    }
    return 0;
}

void rt_pool_destroy(rt_pool *p) { pool_shutdown(p, p->nthreads - 1); }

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

/* ---- Embree errors ---- */

static const char *embree_error_name(int code)
{
    switch (code) {
    case RTC_ERROR_NONE: return "NONE";
    case RTC_ERROR_UNKNOWN: return "UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "CANCELLED";
    default: return "?";
    }
}

/* Embree's error callback: keeps the last message for the failing rt_ call to report. */
static void embree_error(void *user, enum RTCError code, const char *str)
{
    rt_device *dev = user;
    pthread_mutex_lock(&dev->err_mu);
    snprintf(dev->err_msg, sizeof dev->err_msg, "%s", str && *str ? str : "(no message)");
    dev->err_code = (int)code;
    pthread_mutex_unlock(&dev->err_mu);
}

int rt_device_error(rt_device *dev, sp_err *err, const char *what)
{
    /* the calling thread's code (and clear it), then the callback's message */
    enum RTCError e = rtcGetDeviceError(dev->edev);
    char msg[sizeof dev->err_msg];
    pthread_mutex_lock(&dev->err_mu);
    int code = dev->err_code;
    memcpy(msg, dev->err_msg, sizeof msg);
    dev->err_code = RTC_ERROR_NONE;
    dev->err_msg[0] = 0;
    pthread_mutex_unlock(&dev->err_mu);
    if (code == RTC_ERROR_NONE && e == RTC_ERROR_NONE) return 0;
    if (code == RTC_ERROR_NONE)
        return sp_err_set(err, "%s: Embree error %s", what, embree_error_name((int)e));
    return sp_err_set(err, "%s: Embree error %s: %s", what, embree_error_name(code), msg);
}

/* ---- device ---- */

rt_device *rt_device_new(int threads, sp_err *err)
{
    if (threads > RT_MAX_THREADS) {
        sp_err_input(err, "rt_device_new: %d threads requested, at most %d supported", threads,
                     RT_MAX_THREADS);
        return NULL;
    }
    if (threads <= 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        threads = n <= 0 ? 1 : (n > RT_MAX_THREADS ? RT_MAX_THREADS : (int)n);
    }
    rt_sampler_init();
    rt_device *dev = calloc(1, sizeof *dev);
    if (!dev) { sp_err_set(err, "rt_device_new: out of memory"); return NULL; }
    char cfg[64];
    snprintf(cfg, sizeof cfg, "threads=%d,verbose=0", threads);
    dev->edev = rtcNewDevice(cfg);
    if (!dev->edev) {
        sp_err_set(err, "rt_device_new: rtcNewDevice(\"%s\") failed (Embree error %s)", cfg,
                   embree_error_name((int)rtcGetDeviceError(NULL)));
        free(dev);
        return NULL;
    }
    pthread_mutex_init(&dev->err_mu, NULL);
    rtcSetDeviceErrorFunction(dev->edev, embree_error, dev);
    if (rt_pool_init(&dev->pool, threads) != 0) {
        sp_err_set(err, "rt_device_new: could not start %d threads", threads);
        rtcReleaseDevice(dev->edev);
        pthread_mutex_destroy(&dev->err_mu);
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
    pthread_mutex_destroy(&dev->err_mu);
    free(dev);
}

int rt_device_threads(const rt_device *dev) { return dev->pool.nthreads; }
