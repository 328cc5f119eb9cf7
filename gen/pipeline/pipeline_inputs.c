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

int pl_check_inputs(const rcp_recipe *r, sp_err *err)
{
    int n = rcp_hdri_count(r);
    char (*seen)[1024] = calloc((size_t)(n > 0 ? n : 1), sizeof *seen);
    if (!seen) return sp_err_set(err, "out of memory");
    int nseen = 0, rc = 0;
    for (int i = 0; i < n && !rc; i++) {
        char path[1024];
        if (rcp_hdri_resolve(r, rcp_hdri_item(r, i), path, sizeof path, err)) {
            rc = sp_err_mark_input(err);
            break;
        }
        int dup = 0;
        for (int k = 0; k < nseen && !dup; k++) dup = !strcmp(seen[k], path);
        if (dup) continue;
        memcpy(seen[nseen++], path, sizeof path);
        rc = check_hdri_file(path, err);
    }
    free(seen);
    return rc;
}
