/* cmd_render: `sphear-gen render --params ANNOTATION.json -o OUT.png [--model F] [--threads T]`
 * re-renders one sample from its annotation alone: the annotation's "params" (written by
 * smp_write_json) is the sample's whole parameter set, so no recipe is needed. The image is the
 * dataset's bytes for the same model (the dataset's encoder; the extension of -o picks png, jpg
 * or exr). A params object that is damaged, incomplete or out of range is bad input (exit 3). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "dataset.h"
#include "hm.h"
#include "pipeline.h"
#include "sample.h"
#include "sp_file.h"
#include "write.h"

static const char render_usage[] =
    "usage: sphear-gen render --params ANNOTATION.json -o OUT.png [--model FILE] [--threads T]\n"
    "\n"
    "Re-renders the sample an annotation describes from its \"params\" alone (a params object on\n"
    "its own works too). The image equals the dataset's image of that sample (same model).\n"
    "\n"
    "  --params FILE   an annotation (annotations/NNNNNN.json) or its params object\n"
    "  -o FILE         output image: .png, .jpg or .exr\n"
    "  --model FILE    head model (default: $SPHEAR_MODEL or the built one)\n"
    "  --threads T     render threads (default: all cores); never changes the bytes\n"
    "\n"
    "Exit codes: 0 ok, 1 runtime failure, 2 bad command line, 3 bad input (params, model, HDRI).\n";

/* "--opt VALUE" or "--opt=VALUE" at argv[*i]: the value, or NULL if argv[*i] is not opt. */
static const char *opt_value(int argc, char **argv, int *i, const char *opt, int *missing)
{
    size_t n = strlen(opt);
    if (strncmp(argv[*i], opt, n)) return NULL;
    if (argv[*i][n] == '=') return argv[*i] + n + 1;
    if (argv[*i][n]) return NULL;
    if (*i + 1 >= argc) { *missing = 1; return NULL; }
    return argv[++*i];
}

static int render_params(const char *params, const char *out, const char *model, int threads)
{
    sp_err err;
    char *text = NULL;
    size_t len = 0;
    smp_sample s;
    if (smp_init(&s, NULL, &err)) { fprintf(stderr, "sphear-gen render: %s\n", err.msg); return CMD_EXIT_FAIL; }
    int rc = CMD_EXIT_OK;
    hm_model *m = NULL;
    pl_pipeline *pl = NULL;
    uint8_t *rgb8 = NULL;
    void *bytes = NULL;
    size_t blen = 0;
    const char *dot = strrchr(out, '.');
    const char *ext = !dot ? "" : !strcmp(dot, ".jpeg") ? "jpg" : dot + 1;
    char model_path[4096];
    if (strcmp(ext, "png") && strcmp(ext, "jpg") && strcmp(ext, "exr")) {
        fprintf(stderr, "sphear-gen render: -o %s: expected a .png, .jpg or .exr file\n", out);
        smp_free(&s);
        return CMD_EXIT_USAGE;
    }
    if (sp_file_read_all(params, &text, &len, &err)) {
        sp_err_mark_input(&err);
        goto fail;
    }
    if (smp_from_json(&s, text, len, &err)) {
        sp_err_prefix(&err, "%s", params);
        goto fail;
    }
    s.outputs.rgb = 1; /* the image is what is asked for; no masks are written */
    s.outputs.masks = s.outputs.mask_behind_hair = 0;
    if (ds_find_model(model, model_path, sizeof model_path, &err) || hm_model_load(model_path, &m, &err)) {
        sp_err_mark_input(&err);
        goto fail;
    }
    pl = pl_new_settings(&s.image, &s.outputs, m, threads, &err);
    if (!pl) goto fail;
    const pl_result *res;
    if (pl_run(pl, &s, &res, &err)) goto fail;
    rgb8 = malloc((size_t)s.image.width * (size_t)s.image.height * 3);
    if (!rgb8) { sp_err_set(&err, "out of memory"); goto fail; }
    pl_display(pl, res->frame, 0, rgb8);
    if (wr_image_encode(ext, res, rgb8, s.image.jpeg_quality, &bytes, &blen, &err) ||
        sp_file_write_atomic(out, bytes, blen, &err))
        goto fail;
    goto done;
fail:
    fprintf(stderr, "sphear-gen render: %s\n", err.msg);
    rc = err.kind == SP_ERR_INPUT ? CMD_EXIT_INPUT : CMD_EXIT_FAIL;
done:
    free(bytes);
    free(rgb8);
    pl_free(pl);
    hm_model_free(m);
    free(text);
    smp_free(&s);
    return rc;
}

int cmd_render(int argc, char **argv)
{
    const char *params = NULL, *out = NULL, *model = NULL, *v;
    int threads = 0;
    for (int i = 1; i < argc; i++) {
        int missing = 0;
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(render_usage, stdout);
            return CMD_EXIT_OK;
        } else if ((v = opt_value(argc, argv, &i, "--params", &missing))) {
            params = v;
        } else if ((v = opt_value(argc, argv, &i, "-o", &missing))) {
            out = v;
        } else if ((v = opt_value(argc, argv, &i, "--model", &missing))) {
            model = v;
        } else if ((v = opt_value(argc, argv, &i, "--threads", &missing))) {
            char *end;
            long t = strtol(v, &end, 10);
            if (*end || end == v || t < 0 || t > 1024) {
                fprintf(stderr, "sphear-gen render: --threads %s: expected 0..1024\n", v);
                return CMD_EXIT_USAGE;
            }
            threads = (int)t;
        } else {
            fprintf(stderr, "sphear-gen render: %s '%s'\n\n%s", missing ? "missing value after" : "unknown argument",
                    argv[i], render_usage);
            return CMD_EXIT_USAGE;
        }
    }
    if (!params || !out) {
        fprintf(stderr, "sphear-gen render: --params and -o are required\n\n%s", render_usage);
        return CMD_EXIT_USAGE;
    }
    return render_params(params, out, model, threads);
}
