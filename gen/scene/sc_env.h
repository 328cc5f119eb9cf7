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
 * A cache (sc_env_cache) keeps decoded environments by path, least recently used dropped
 * first, bounded by bytes (lighting.cache_mb) and by an entry count, so a run drawing from 500
 * maps holds only as many as fit. A map costs sc_env_bytes: 24 bytes per texel (radiance,
 * probability and alias table) + 8 per row + 96 KiB for the blurred copy: 50.4 MB
 * for 2048x1024, 12.7 MB for 1024x512.
 *
 * Ownership: an sc_env owns its rt_env; free with sc_env_free. Cache entries belong to the
 * cache and live until it is freed or they are evicted: an entry returned by sc_env_cache_get
 * stays valid until the next sc_env_cache_get or set_budget on that cache. */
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

/* Bytes an environment holds (tables, blurred copy, struct). */
size_t sc_env_bytes(const sc_env *e);

#define SC_ENV_CACHE_DEFAULT_BYTES ((size_t)512 << 20) /* lighting.cache_mb's default */

typedef struct sc_env_cache sc_env_cache;
/* At most capacity entries and (sc_env_cache_set_budget) bytes; the budget starts at
 * SC_ENV_CACHE_DEFAULT_BYTES. */
sc_env_cache *sc_env_cache_new(int capacity, unsigned flags);
void sc_env_cache_free(sc_env_cache *c);
/* Sets the byte bound, evicting least recently used entries down to it (one entry is kept
 * however large it is). */
void sc_env_cache_set_budget(sc_env_cache *c, size_t bytes);
/* The environment of path, loaded on first use; least recently used entries are evicted until
 * the new one fits the count and the byte bound (a map larger than the bound alone is kept
 * alone). */
const sc_env *sc_env_cache_get(sc_env_cache *c, const char *path, sp_err *err);
/* Bytes held now and the most ever held (sc_env_bytes of the entries); entries held. */
size_t sc_env_cache_bytes(const sc_env_cache *c);
size_t sc_env_cache_peak_bytes(const sc_env_cache *c);
int sc_env_cache_count(const sc_env_cache *c);

#endif
