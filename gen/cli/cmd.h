/* cmd: the sphear-gen subcommands. Each takes the arguments after its name (argv[0] is the
 * subcommand name) and returns the process exit code (see main.c for the table). */
#ifndef CMD_H
#define CMD_H

#include "sp_err.h"

enum {
    CMD_EXIT_OK = 0,
    CMD_EXIT_FAIL = 1,  /* runtime failure: a render, a write, memory */
    CMD_EXIT_USAGE = 2, /* bad command line */
    CMD_EXIT_INPUT = 3, /* bad input: recipe, model file, HDRI, sources */
    CMD_EXIT_UNAVAILABLE = 4, /* a tool the command needs is not there (submit: sbatch) */
    CMD_EXIT_INCOMPLETE = 5   /* finalize: samples are missing (listed, with commands) */
};

/* The exit code of a failed command from its error: CMD_EXIT_INPUT for an error of kind
 * SP_ERR_INPUT (sp_err_input, sp_err_mark_input), else CMD_EXIT_FAIL. Every subcommand maps its
 * errors through this, so a bad model file or HDRI exits 3 whichever command read it. */
int cmd_exit_code(const sp_err *err);

int cmd_run(int argc, char **argv);         /* gen/cmd_run.c:  RECIPE [-n N] ... */
int cmd_check(int argc, char **argv);       /* gen/cmd_run.c:  check RECIPE (the run's parser) */
int cmd_toml_decode(int argc, char **argv); /* gen/cmd_toml.c: toml-test decoder */
int cmd_model(int argc, char **argv);       /* gen/cmd_model.c: model build|export */
int cmd_preview(int argc, char **argv);     /* gen/cmd_run.c:  preview RECIPE -n 16 -o sheet.png */
int cmd_view(int argc, char **argv);        /* gen/cmd_view.c: view DIR -o sheet.png | --html */
int cmd_hair(int argc, char **argv);        /* gen/cmd_hair.c: hair styles / import */
int cmd_appearance(int argc, char **argv);  /* gen/cmd_appearance.c: appearance contact sheet */
int cmd_submit(int argc, char **argv);      /* gen/cmd_submit.c: Slurm array job + finalize job */
int cmd_finalize(int argc, char **argv);    /* gen/cmd_finalize.c: check all samples, dataset files */
int cmd_status(int argc, char **argv);      /* gen/cmd_finalize.c: progress from the files */
int cmd_render(int argc, char **argv);      /* gen/cmd_render.c: render --params ANNOTATION -o OUT */
int cmd_scene(int argc, char **argv);       /* gen/cmd_scene.c: scene export RECIPE --only I -o DIR */

#endif
