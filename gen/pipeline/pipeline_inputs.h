/* pipeline_inputs: every input file a recipe can make the pipeline read, checked up front.
 *
 * A run reads an HDRI the first time a sample draws it, which may be hours in; a broken file
 * must stop the run (and `sphear-gen check`) before the first sample is written, naming the
 * file. This is the one place that knows which inputs a recipe names and what "valid" means
 * for each, so `check` and the dataset run cannot disagree. */
#ifndef PL_PIPELINE_INPUTS_H
#define PL_PIPELINE_INPUTS_H

#include "recipe.h"
#include "sp_err.h"

/* Decodes and validates every input file the recipe can draw: each HDRI of lighting.hdri's
 * choices (resolved with rcp_hdri_resolve; a folder or glob item: every file it matches, and
 * at least one), and, when background.mode can be "image" or background.images is set, every
 * file background.images matches (sc_bg_image_check; each item must match one). HDRIs:
 * readable, dimensions > 0, 3+
 * channels, every value finite and >= 0 (up to the slight negative ringing of filtered maps,
 * see pipeline_inputs.c). Errors are sp_err_input naming the file.
 * Every item of the choice is checked, zero-weight ones included (a listed file is meant to
 * exist). Returns 0, or -1 with err filled for the first bad file. Reads files only, one at
 * a time; keeps nothing (500 maps cost the memory of the largest one). */
int pl_check_inputs(const rcp_recipe *r, sp_err *err);

#endif
