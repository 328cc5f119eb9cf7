/* rt_internal: the private state behind rt.h's opaque handles, shared by the rt_*.c files.
 *
 * A scene keeps its geometry twice: positions and indices in Embree's own buffers (what the BVH
 * is built on), and the shading data (normals, uvs, template attribute, per-primitive material
 * and label) in plain arrays indexed by Embree's geomID/primID, so a hit is shaded without
 * rtcInterpolate. Geometry ids are dense: Embree's geomID is our index into scene->geoms. */
#ifndef RT_INTERNAL_H
#define RT_INTERNAL_H

#include <embree3/rtcore.h>
#include <pthread.h>
#include <stdint.h>

#include "rt.h"
#include "rt_hairbsdf.h"
#include "sp_math.h"

/* ---- thread pool ---- */
typedef void (*rt_job_fn)(void *ctx, int item, int thread);

typedef struct rt_pool {
    int nthreads;              /* including the caller */
    pthread_t *workers;        /* nthreads - 1 */
    pthread_mutex_t mu;
    pthread_cond_t wake, done;
    rt_job_fn fn;
    void *ctx;
    int nitems, next_item, active, generation, quit;
} rt_pool;

struct rt_device {
    RTCDevice edev;
    rt_pool pool;
    /* The last message of Embree's error callback (which may run on any thread, Embree's own
     * build threads included), until rt_device_error takes it; guarded by err_mu. */
    pthread_mutex_t err_mu;
    char err_msg[512];
    int err_code; /* enum RTCError of err_msg, RTC_ERROR_NONE when empty */
};

/* If Embree reported an error since the last call (its callback's message or the calling
 * thread's error code), takes and clears it, fills err with "what: Embree error NAME: message"
 * and returns -1; returns 0 when there is none. */
int rt_device_error(rt_device *dev, sp_err *err, const char *what);

struct rt_texture {
    int w, h, c, wrap, refs;
    float *data;
};

enum rt_geom_kind { RT_GEOM_MESH = 0, RT_GEOM_CURVES = 1 };

typedef struct rt_geom {
    enum rt_geom_kind kind;
    RTCGeometry g;
    int nv, nprim;
    float *normals, *uvs, *attrib;  /* mesh per-vertex (NULL if absent) */
    uint32_t *tris;                  /* mesh: copy of the indices (for shading) */
    float *pos;                      /* mesh: Embree's vertex buffer (owned by Embree) */
    int32_t *prim_material;          /* per triangle / per curve segment */
    uint16_t *prim_label;
    float *seg_attrib;               /* curves: 3 per segment */
    int flat;                        /* curves: flat ribbons */
    int has_dielectric;              /* some primitive uses a DIELECTRIC material */
    int has_aov_transparent;
} rt_geom;

/* What rt_scene_add_material derives once per material for the shading hot path. */
typedef struct rt_mat_cache {
    rt_hair_params hair_params; /* HAIR: the fibre's parameters */
    rt_hair_prep hair;          /* HAIR: prepared Chiang constants of them */
    sp_v3 hair_albedo;          /* HAIR on curves: rt_hair_albedo of hair_params (the AOV) */
    sp_v3 mesh_albedo;          /* HAIR on meshes: of the melanin at default roughness */
} rt_mat_cache;

struct rt_scene {
    rt_device *dev;
    RTCScene es;
    rt_scene_opts opts;
    rt_geom *geoms;
    int ngeoms, capgeoms;
    rt_material *mats;
    int nmats, capmats;
    rt_mat_cache *mcache;   /* capmats, parallel to mats */
    int committed;
};

/* ---- environment ---- */
typedef struct rt_env_texel {
    float rgb[3];
    float prob;            /* probability of choosing this texel (sums to 1) */
} rt_env_texel;

typedef struct rt_env_alias {
    float q;               /* keep this texel if u < q, else take alias */
    uint32_t alias;
} rt_env_alias;

struct rt_env {
    int w, h;              /* 1x1 for constant */
    rt_env_texel *tex;     /* w*h: radiance and probability together (one cache line per lookup) */
    rt_env_alias *row_alias;  /* h: alias table over rows (marginal) */
    rt_env_alias *alias;      /* w*h: per-row alias tables over the texels of the row */
    int constant;
};

/* Lookup of radiance along a local (unrotated) map direction. */
sp_v3 rt_env_lookup(const rt_env *env, sp_v3 d);
/* Samples a local direction from u[0..3] (row + position, coin, column + position, coin);
 * returns radiance and the solid-angle pdf. */
sp_v3 rt_env_sample(const rt_env *env, const float u[4], sp_v3 *dir, float *pdf);
float rt_env_pdf(const rt_env *env, sp_v3 d);
/* Bilinear radiance, for what the camera sees directly (not consistent with the sampling pdf,
 * so only for camera rays and their specular continuations, where no MIS is involved). */
sp_v3 rt_env_lookup_smooth(const rt_env *env, sp_v3 d);
/* Radiance and pdf together (one texel fetch). */
sp_v3 rt_env_lookup_pdf(const rt_env *env, sp_v3 d, float *pdf);
/* Direction <-> map coordinates (s, t) in [0,1)^2 (t = 0 at the zenith). */
sp_v3 rt_env_dir(float s, float t);
void rt_env_st(sp_v3 d, float *s, float *t);

/* ---- textures ---- */
/* Bilinear lookup; writes c channels to out (up to 4). */
void rt_texture_sample(const rt_texture *tex, float u, float v, float *out);

/* ---- pool ---- */
/* Starts nthreads - 1 workers. On failure returns -1 with nothing left to destroy (workers
 * that did start are stopped and joined). */
int rt_pool_init(rt_pool *p, int nthreads);
/* Test hook (compiled in every build, white-box tests only; -1 = off): k = 0 makes the next
 * rt_pool_init fail as if its worker array could not be allocated, k >= 1 as if starting worker
 * k failed after workers 1..k-1 started. Reset to -1 by the failing call. */
extern int rt_pool_test_fail_at;
void rt_pool_destroy(rt_pool *p);
/* Runs fn(ctx, item, thread) for item in [0, nitems) on all threads; returns when done. */
void rt_pool_run(rt_pool *p, int nitems, rt_job_fn fn, void *ctx);

#endif
