/* sp_paths: where the project's own data is found at run time, with no path of the build
 * machine compiled in.
 *
 * The data root is the folder holding recipes/, assets/ and node_modules/: a checkout, or an
 * installed tree (<prefix>/share/sphear-gen, laid out the same way by `cmake --install`). It is
 * found, in this order:
 *   1. $SPHEAR_ROOT, if set (an error if it is not a data root);
 *   2. walking up from the running executable's folder (/proc/self/exe): the first folder that
 *      holds recipes/default.toml and CMakeLists.txt (a checkout: binaries in build folders and their
 *      subfolders), or share/sphear-gen/recipes/default.toml (an install: <prefix>/bin).
 * Every product path that was "SPHEAR_SOURCE_DIR/..." is sp_root_path("...").
 *
 * The head model file: the path given (--model), else $SPHEAR_MODEL, else
 * <root>/assets/sphear-head.safetensors. Blender's HDRIs (the default lighting.search_path):
 * SP_BLENDER_HDRI_DIR, the folder Debian's blender-data package installs them to; sp_find_hdri
 * finds an HDRI by name in such folders. */
#ifndef SP_PATHS_H
#define SP_PATHS_H

#include <stddef.h>

#include "sp_err.h"

#define SP_BLENDER_HDRI_DIR "/usr/share/blender/datafiles/studiolights/world"

/* The data root into out (no trailing slash). -1 with err (kind input) if none is found. The
 * answer is computed once per process (thread-safe) and cached. */
int sp_root_dir(char *out, size_t n, sp_err *err);

/* <root>/<rel> into out. -1 with err if there is no root or the result does not fit. */
int sp_root_path(const char *rel, char *out, size_t n, sp_err *err);

/* The model file to load: explicit (if non-NULL and non-empty), else $SPHEAR_MODEL (if set and
 * non-empty), else <root>/assets/sphear-head.safetensors. Does not check that it exists.
 * *source (may be NULL) gets "--model", "$SPHEAR_MODEL" or "default", for messages. */
int sp_model_path(const char *explicit_path, char *out, size_t n, const char **source, sp_err *err);

/* An HDRI by name or path: item is a path (returned as is) if it holds a '/' or ends in .exr or
 * .hdr; a bare NAME is NAME.exr in the first of dirs[0..ndirs) that has it. -1 with err (kind
 * input) naming the folders if none has it, or if the result does not fit. Callers pass their
 * search folders (a recipe's lighting.search_path; else SP_BLENDER_HDRI_DIR). */
int sp_find_hdri(const char *item, const char *const *dirs, int ndirs, char *out, size_t n, sp_err *err);

/* File sets (lighting.hdri = a folder or a folder and a wildcard name such as "*.exr";
 * background.images = ["photos/"]): a pattern is an
 * item whose last component holds a wildcard (*, ? or [...], fnmatch rules; the folder part
 * has none), or that ends in '/', or that names an existing folder (every file in it). Only
 * regular files whose name ends in one of exts (case-insensitive, e.g. ".exr") count; hidden
 * files (leading '.') never do. Matches are sorted by strcmp, so a draw by index is the same
 * on every machine that holds the same names. */
int sp_path_is_pattern(const char *item);
/* The files of pattern (see above; a non-pattern is returned as the one match, unchecked):
 * *out is a malloc'd array of *count malloc'd full paths (folder part as given), caller frees
 * with sp_glob_free. Returns 0 (count may be 0), or -1 with err (kind input) if the folder
 * cannot be read. exts is NULL-terminated. */
int sp_glob_files(const char *pattern, const char *const *exts, char ***out, int *count, sp_err *err);
void sp_glob_free(char **list, int count);

#endif
