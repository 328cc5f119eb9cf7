/* cmd_model: placeholder until its issue lands. */
#include "cmd.h"
#include <stdio.h>
int cmd_model(int argc, char **argv)
{
    (void)argc;
    fprintf(stderr, "sphear-gen %s: not available yet\n", argv[0]);
    return CMD_EXIT_UNAVAILABLE;
}
