/* Every constructor of render/ reports its failures through sp_err, and Embree's own messages
 * reach the sp_err of the failing call:
 * - rt_texture_new, rt_env_new_constant, rt_frame_new, rt_device_new return NULL with a message
 *   on bad arguments (before, the first three returned NULL without one, and rt_device_new
 *   silently capped the thread count);
 * - an Embree error (provoked through the device's Embree handle: an invalid geometry type)
 *   is picked up by the device's error callback, also when it happens on another thread, and
 *   rt_device_error turns it into "what: Embree error CODE: <Embree's text>", once;
 * - a thread pool that cannot start (forced by the pool's test hook: the worker array, or the
 *   third worker) fails rt_device_new cleanly with a message (before: a NULL dereference in
 *   the pool's teardown when the worker array could not be allocated). */
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "rt_internal.h"
#include "rt_testutil.h"

static void expect_msg(const sp_err *err, const char *what, const char *needle)
{
    printf("%s: \"%s\"\n", what, err->msg);
    CHECK(strstr(err->msg, needle) != NULL, "%s: message \"%s\" lacks \"%s\"", what, err->msg, needle);
}

static void *bad_geometry(void *arg)
{
    rt_device *dev = arg;
    RTCGeometry g = rtcNewGeometry(dev->edev, (enum RTCGeometryType)12345);
    if (g) rtcReleaseGeometry(g);
    return NULL;
}

int main(void)
{
    sp_err err;
    float px[4] = {1, 2, 3, 4};

    memset(&err, 0, sizeof err);
    CHECK(rt_texture_new(0, 1, 3, px, RT_WRAP_REPEAT, 0, &err) == NULL, "0-wide texture accepted");
    expect_msg(&err, "texture 0x1", "rt_texture_new");
    memset(&err, 0, sizeof err);
    CHECK(rt_texture_new(1, 1, 5, px, RT_WRAP_REPEAT, 0, &err) == NULL, "5-channel texture accepted");
    expect_msg(&err, "texture 5 channels", "1..4 channels");
    memset(&err, 0, sizeof err);
    CHECK(rt_texture_new(1, 1, 1, NULL, RT_WRAP_REPEAT, 0, &err) == NULL, "texture without data accepted");
    expect_msg(&err, "texture no data", "no data");

    memset(&err, 0, sizeof err);
    CHECK(rt_env_new_constant(1, NAN, 1, &err) == NULL, "NaN environment accepted");
    expect_msg(&err, "env NaN", "rt_env_new_constant");
    memset(&err, 0, sizeof err);
    CHECK(rt_env_new_constant(-1, 0, 0, &err) == NULL, "negative environment accepted");
    expect_msg(&err, "env negative", "rt_env_new_constant");
    rt_env *env = rt_env_new_constant(0.5f, 0.5f, 0.5f, &err);
    CHECK(env != NULL, "constant env: %s", err.msg);
    rt_env_free(env);

    memset(&err, 0, sizeof err);
    CHECK(rt_frame_new(0, 4, &err) == NULL, "0x4 frame accepted");
    expect_msg(&err, "frame 0x4", "rt_frame_new");

    memset(&err, 0, sizeof err);
    CHECK(rt_device_new(RT_MAX_THREADS + 1, &err) == NULL, "%d threads accepted", RT_MAX_THREADS + 1);
    expect_msg(&err, "too many threads", "at most");
    CHECK(err.kind == SP_ERR_INPUT, "too many threads is not bad input");

    /* the pool cannot start: no worker array (the old NULL dereference), then worker 3 */
    for (int k = 0; k <= 3; k += 3) {
        memset(&err, 0, sizeof err);
        rt_pool_test_fail_at = k;
        rt_device *bad = rt_device_new(4, &err);
        CHECK(bad == NULL, "device started although pool start %d failed", k);
        rt_device_free(bad);
        expect_msg(&err, k ? "pool worker 3 fails" : "pool array fails", "could not start 4 threads");
        CHECK(rt_pool_test_fail_at == -1, "test hook not reset");
    }

    rt_device *dev = rt_device_new(2, &err);
    REQUIRE(dev, "%s", err.msg);
    CHECK(rt_device_threads(dev) == 2, "threads %d", rt_device_threads(dev));
    memset(&err, 0, sizeof err);
    CHECK(rt_device_error(dev, &err, "fresh") == 0, "error on a fresh device: %s", err.msg);

    /* an Embree error on this thread */
    bad_geometry(dev);
    memset(&err, 0, sizeof err);
    CHECK(rt_device_error(dev, &err, "provoked") == -1, "Embree's error was not seen");
    expect_msg(&err, "Embree error", "provoked: Embree error ");
    expect_msg(&err, "Embree's text", "invalid geometry type");
    memset(&err, 0, sizeof err);
    CHECK(rt_device_error(dev, &err, "again") == 0, "the error was reported twice: %s", err.msg);

    /* an Embree error on another thread (Embree's build threads call the callback too) */
    pthread_t th;
    REQUIRE(pthread_create(&th, NULL, bad_geometry, dev) == 0, "pthread_create");
    pthread_join(th, NULL);
    memset(&err, 0, sizeof err);
    CHECK(rt_device_error(dev, &err, "other thread") == -1, "an error on another thread was lost");
    expect_msg(&err, "other thread", "other thread: Embree error ");
    expect_msg(&err, "other thread's text", "invalid geometry type");

    /* the device still works afterwards */
    rt_scene *s = rt_scene_new(dev, NULL, &err);
    REQUIRE(s, "%s", err.msg);
    rt_material m = rt_material_default(RT_MAT_DIFFUSE);
    int mi = rt_scene_add_material(s, &m, &err);
    float c[3] = {0, 0, 0};
    tu_mesh sp = tu_sphere(c, 1.0f, 8, 4);
    tu_add(s, &sp, mi, 1, 0, NULL);
    tu_mesh_free(&sp);
    CHECK(rt_scene_commit(s, &err) == 0, "commit after the errors: %s", err.msg);
    rt_scene_free(s);
    rt_device_free(dev);
    return sp_test_result();
}
