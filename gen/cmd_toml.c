/* cmd_toml: placeholder until its issue lands. */
#include "cmd.h"
#include <stdio.h>
int cmd_check(int argc, char **argv)
{
    (void)argc;
    fprintf(stderr, "sphear-gen %s: not available yet\n", argv[0]);
    return CMD_EXIT_UNAVAILABLE;
}
int cmd_toml_decode(int argc, char **argv)
{
    (void)argc;
    fprintf(stderr, "sphear-gen %s: not available yet\n", argv[0]);
    return CMD_EXIT_UNAVAILABLE;
}
