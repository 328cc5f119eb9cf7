/* sphear-gen: command-line entry. Dispatches to the subcommands in cmd.h.
 *
 * Exit codes: 0 success; 1 runtime failure; 2 bad command line; 3 bad input (recipe,
 * model file, HDRI, sources); 4 a tool a command needs is missing (submit: sbatch); 5 finalize:
 * samples missing. */
#include <stdio.h>
#include <string.h>

#include "cmd.h"
#include "rt.h" /* RT_MAX_THREADS */

#define SP_STR(x) #x
#define SP_XSTR(x) SP_STR(x)

static const char usage[] =
    "usage: sphear-gen RECIPE.toml [-n N] [-o DIR] [--seed S] [--threads T]\n"
    "                  [--shard K/N] [--only I] [--model FILE] [--set key.path=value]...\n"
    "       sphear-gen check RECIPE.toml [--set key.path=value]...   (see 'check --help')\n"
    "       sphear-gen preview RECIPE.toml [-n 16] [-o sheet.png]  (see 'preview --help')\n"
    "       sphear-gen view DIR [-o sheet.png] [-n N | --only I,...] | --html  (see 'view --help')\n"
    "       sphear-gen model build [--ict DIR] [--facemesh FILE] [-o MODEL]\n"
    "       sphear-gen model export -o DIR [--identity-seed S] [--expression NAME]\n"
    "                  [--gaze-yaw-deg Y] [--gaze-pitch-deg P]\n"
    "       sphear-gen hair ...        (hair styles; see 'sphear-gen hair --help')\n"
    "       sphear-gen appearance ...  (appearance sheets; see 'sphear-gen appearance --help')\n"
    "       sphear-gen submit RECIPE.toml -o DIR --shards N ...  (Slurm; see 'submit --help')\n"
    "       sphear-gen finalize DIR  (check every sample, write manifest, splits, exports)\n"
    "       sphear-gen status DIR    (progress of a running or stopped dataset)\n"
    "       sphear-gen render --params ANNOTATION.json -o OUT.png [--model FILE]  (one sample again)\n"
    "       sphear-gen scene export RECIPE.toml --only I -o DIR  (plain scene files for other\n"
    "                  renderers, e.g. Blender Cycles; see 'scene --help')\n"
    "       sphear-gen toml-decode     (toml-test decoder: TOML on stdin, tagged JSON out)\n"
    "       sphear-gen --help | --version\n"
    "\n"
    "Renders a synthetic face dataset described by a TOML recipe: RGB images, 478 FaceMesh\n"
    "landmarks with visibility, dense template-coordinate masks and labels.\n"
    "\n"
    "  -n N              number of samples, 1..1000000000 (default: dataset.count)\n"
    "  -o DIR            output directory (default: out/<dataset.name>)\n"
    "  --seed S          recipe seed, 0..1000000000000000 (default: dataset.seed)\n"
    "  --threads T       render threads, 1.." SP_XSTR(RT_MAX_THREADS) " (default: all cores, at most\n"
    "                    " SP_XSTR(RT_MAX_THREADS) "); never changes the bytes\n"
    "  --shard K/N       render only samples i with i % N == K (0 <= K < N)\n"
    "  --only I          render only sample I (0 <= I < N), exactly as a full run would\n"
    "  --model FILE      head model (default: $SPHEAR_MODEL or the built one)\n"
    "  --set key=value   override a recipe value, e.g. --set image.width=512 (repeatable)\n"
    "  Every long option also takes its value as --option=value.\n"
    "\n"
    "Exit codes: 0 ok, 1 runtime failure, 2 bad command line, 3 bad input\n"
    "(recipe, model file, HDRI, sources), 4 a tool the command needs is missing (submit:\n"
    "sbatch), 5 finalize: samples missing.\n";

int cmd_exit_code(const sp_err *err)
{
    return err && err->kind == SP_ERR_INPUT ? CMD_EXIT_INPUT : CMD_EXIT_FAIL;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage, stderr);
        return CMD_EXIT_USAGE;
    }
    const char *c = argv[1];
    if (!strcmp(c, "--help") || !strcmp(c, "-h") || !strcmp(c, "help")) {
        fputs(usage, stdout);
        return CMD_EXIT_OK;
    }
    if (!strcmp(c, "--version")) {
        printf("sphear-gen %s\n", SPHEAR_VERSION);
        return CMD_EXIT_OK;
    }
    if (!strcmp(c, "check")) return cmd_check(argc - 1, argv + 1);
    if (!strcmp(c, "toml-decode")) return cmd_toml_decode(argc - 1, argv + 1);
    if (!strcmp(c, "model")) return cmd_model(argc - 1, argv + 1);
    if (!strcmp(c, "preview")) return cmd_preview(argc - 1, argv + 1);
    if (!strcmp(c, "view")) return cmd_view(argc - 1, argv + 1);
    if (!strcmp(c, "hair")) return cmd_hair(argc - 1, argv + 1);
    if (!strcmp(c, "appearance")) return cmd_appearance(argc - 1, argv + 1);
    if (!strcmp(c, "submit")) return cmd_submit(argc - 1, argv + 1);
    if (!strcmp(c, "finalize")) return cmd_finalize(argc - 1, argv + 1);
    if (!strcmp(c, "status")) return cmd_status(argc - 1, argv + 1);
    if (!strcmp(c, "render")) return cmd_render(argc - 1, argv + 1);
    if (!strcmp(c, "scene")) return cmd_scene(argc - 1, argv + 1);
    if (c[0] == '-') {
        fprintf(stderr, "sphear-gen: unknown option '%s'\n\n%s", c, usage);
        return CMD_EXIT_USAGE;
    }
    return cmd_run(argc, argv); /* argv[1] is the recipe */
}
