/* sc_env: the lighting environment of a head scene: an HDRI found by name, loaded into an
 * rt_env, and the blurred copy of it that background.mode = "hdri_blur" composites behind
 * the head.
 *
 * Names: a bare NAME is NAME.exr in the first search folder that has it (default: Blender's
 * studio worlds, SP_BLENDER_HDRI_DIR); anything with a '/' or ending in .exr/.hdr is a path
 * (sp_find_hdri in base/sp_paths.h).
 * Loading: any channel count (1 or 2 channels are replicated to RGB, extra channels dropped);
 * SC_ENV_NORMALISE scales the map to a mean (solid-angle weighted) luminance of 1, so a grey
 * card's albedo reads true (the appearance sheet); SC_ENV_BLUR keeps a 128x64 box-blurred
 * lat-long copy for compositing. An unreadable or invalid file (negative or non-finite
 * values) is bad input (sp_err kind input); memory is a runtime error.
 * A cache (sc_env_cache) keeps the last few environments by path for runs that switch between
 * a handful of HDRIs per sample.
 *
 * Ownership: an sc_env owns its rt_env; free with sc_env_free. Cache entries belong to the
 * cache and live until it is freed or they are evicted (at most `capacity` are kept). */
#ifndef SC_ENV_H
#define SC_ENV_H

#include <stddef.h>

#include "rt.h"
#include "sp_err.h"

enum { SC_ENV_BLUR = 1 << 0, SC_ENV_NORMALISE = 1 << 1 };

typedef struct sc_env sc_env;

/* The HDRI file of a name or path; dirs NULL (ndirs 0): SP_BLENDER_HDRI_DIR. */
int sc_hdri_path(const char *name, const char *const *dirs, int ndirs, char *out, size_t n, sp_err *err);

/* Loads an HDRI (a lat-long image) with the SC_ENV_ flags. NULL with err on failure. */
sc_env *sc_env_load(const char *path, unsigned flags, sp_err *err);
/* A constant environment (no blurred copy). NULL on allocation failure. */
sc_env *sc_env_constant(float r, float g, float b, sp_err *err);
void sc_env_free(sc_env *e);

const rt_env *sc_env_rt(const sc_env *e);
const char *sc_env_path(const sc_env *e); /* "" for a constant environment */

/* Adds the blurred environment (SC_ENV_BLUR) behind a frame rendered with a transparent
 * background: each pixel's camera ray looks the blurred map up, with the rotation and exposure
 * the renderer applied (rt_settings env_rotation_deg, env_exposure_ev). No-op without a blurred
 * copy. */
void sc_env_composite_blur(const sc_env *e, rt_frame *f, const rt_camera *c, float rot_deg, float ev);

typedef struct sc_env_cache sc_env_cache;
sc_env_cache *sc_env_cache_new(int capacity, unsigned flags);
void sc_env_cache_free(sc_env_cache *c);
/* The environment of path, loaded on first use (oldest evicted when full). */
const sc_env *sc_env_cache_get(sc_env_cache *c, const char *path, sp_err *err);

#endif
