/* pipeline_inputs: see pipeline_inputs.h.
 *
 * Each HDRI is decoded in full with the same reader the pipeline uses (img_read_float), so a
 * file that passes here is one the pipeline can load: a truncated EXR fails in the decoder,
 * and the value scan catches what decodes but cannot be lit with (NaN, infinities, negative
 * radiance, which would poison every path that sees them).
 *
 * "Values >= 0" has one tolerance: filtered and compressed maps ring slightly below zero near
 * sharp edges (every one of Blender's studio worlds does, down to -2.5% of the image's mean
 * value; the renderer clamps them to 0). So a negative value is an error only below
 * -HDRI_NEG_TOL times the mean of all values: a signed map (normals, displacement) or a
 * corrupt one is refused, a real environment is not. Paths are deduplicated: a name
 * and a path may resolve to the same file. Cost: one decode per distinct file (the Blender
 * studio worlds take milliseconds each). */
#include "pipeline_inputs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "img.h"
#include "sample.h"
#include "sc_background.h"
#include "sp_paths.h"

#define HDRI_NEG_TOL 0.1 /* tolerated negative ringing, as a fraction of the image's mean */

/* Checks one decoded image; 0 or -1 with err naming path. */
static int check_hdri_file(const char *path, sp_err *err)
{
    int w = 0, h = 0, c = 0;
    float *data = NULL;
    if (img_read_float(path, &w, &h, &c, &data, err)) { /* its message names the file */
        sp_err_mark_input(err);
        return sp_err_prefix(err, "lighting.hdri");
    }
    int rc = 0;
    if (w <= 0 || h <= 0) rc = sp_err_input(err, "lighting.hdri: %s: empty image (%d x %d pixels)", path, w, h);
    else if (c < 3)
        rc = sp_err_input(err, "lighting.hdri: %s: %d channel%s, expected RGB (3 or more)", path, c, c == 1 ? "" : "s");
    else {
        size_t n = (size_t)w * (size_t)h * (size_t)c, bad = n;
        double sum = 0;
        for (size_t i = 0; i < n && bad == n; i++) {
            if (!isfinite(data[i])) bad = i;
            else sum += data[i];
        }
        double tol = sum > 0 ? HDRI_NEG_TOL * sum / (double)n : 0;
        for (size_t i = 0; i < n && bad == n; i++)
            if (data[i] < -tol) bad = i;
        if (bad < n) {
            float v = data[bad];
            size_t px = bad / (size_t)c;
            char what[64];
            if (isnan(v)) snprintf(what, sizeof what, "NaN");
            else if (isinf(v)) snprintf(what, sizeof what, "%cinf", v > 0 ? '+' : '-');
            else snprintf(what, sizeof what, "%g, below -%g (%g%% of the mean value)", v, tol, 100 * HDRI_NEG_TOL);
            rc = sp_err_input(err, "lighting.hdri: %s: pixel (%zu, %zu) channel %zu is %s; expected finite "
                              "values >= 0", path, px % (size_t)w, px / (size_t)w, bad % (size_t)c, what);
        }
    }
    free(data);
    return rc;
}

/* Adds path to the seen list (sorted insertion would be faster; a linear scan over a few
 * hundred paths is microseconds against a decode). 1 if new, 0 if seen, -1 out of memory. */
static int see(char ***seen, int *n, int *cap, const char *path)
{
    for (int k = 0; k < *n; k++)
        if (!strcmp((*seen)[k], path)) return 0;
    if (*n == *cap) {
        int nc = *cap ? 2 * *cap : 64;
        char **ns = realloc(*seen, sizeof *ns * (size_t)nc);
        if (!ns) return -1;
        *seen = ns;
        *cap = nc;
    }
    size_t l = strlen(path) + 1;
    if (!((*seen)[*n] = malloc(l))) return -1;
    memcpy((*seen)[(*n)++], path, l);
    return 1;
}

/* The background images, if a draw can use them: every item must match a file, and every file
 * must decode (one at a time, nothing kept). */
static int check_backgrounds(const rcp_recipe *r, sp_err *err)
{
    const rcp_dist *m = rcp_dist_get(r, "background.mode");
    int uses = 0;
    for (int i = 0; i < rcp_dist_choice_count(m) && !uses; i++) uses = !strcmp(rcp_dist_choice_name(m, i), "image");
    int ni = rcp_strings_count(r, "background.images");
    if (!uses && !ni) return 0;
    if (uses && !ni)
        return sp_err_input(err, "%s: background.mode can be \"image\" but background.images is empty "
                            "(expected files, folders or globs of photos)", rcp_path(r));
    static const char *const exts[] = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", NULL};
    for (int i = 0; i < ni; i++) {
        const char *item = rcp_strings_item(r, "background.images", i);
        char **list;
        int n;
        if (sp_glob_files(item, exts, &list, &n, err)) return sp_err_prefix(err, "%s: background.images", rcp_path(r));
        int rc = 0;
        if (!n) rc = sp_err_input(err, "%s: background.images: \"%s\" matches no image file (.png, .jpg, .jpeg, "
                                  ".exr, .hdr, .tif)", rcp_path(r), item);
        for (int k = 0; k < n && !rc; k++) rc = sc_bg_image_check(list[k], err);
        sp_glob_free(list, n);
        if (rc) return -1;
    }
    return 0;
}

int pl_check_inputs(const rcp_recipe *r, sp_err *err)
{
    static const char *const exts[] = {".exr", ".hdr", NULL};
    int n = rcp_hdri_count(r);
    char **seen = NULL;
    int nseen = 0, cap = 0, rc = 0;
    for (int i = 0; i < n && !rc; i++) {
        const char *item = rcp_hdri_item(r, i);
        char **list = NULL;
        int nl = 0;
        if (sp_path_is_pattern(item)) { /* a folder or glob: every file it matches */
            if (sp_glob_files(item, exts, &list, &nl, err)) rc = sp_err_prefix(err, "%s: lighting.hdri", rcp_path(r));
            else if (!nl)
                rc = sp_err_input(err, "%s: lighting.hdri: \"%s\" matches no .exr or .hdr file", rcp_path(r), item);
        } else {
            char path[1024];
            if (rcp_hdri_resolve(r, item, path, sizeof path, err)) rc = sp_err_mark_input(err);
            else if (sp_glob_files(path, exts, &list, &nl, err)) rc = -1; /* the one path */
        }
        for (int k = 0; k < nl && !rc; k++) {
            int fresh = see(&seen, &nseen, &cap, list[k]);
            if (fresh < 0) rc = sp_err_set(err, "out of memory");
            else if (fresh) rc = check_hdri_file(list[k], err);
        }
        sp_glob_free(list, nl);
    }
    sp_glob_free(seen, nseen);
    return rc ? rc : check_backgrounds(r, err);
}
