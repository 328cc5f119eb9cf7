/* test_cli: the error paths of the commands that render a head through gen/scene.
 *
 * `appearance sheet --hdri` with a corrupt file and with an unknown name, and `hair render
 * --hdri` with an unknown name, fail as bad input (exit 3) with a message naming the HDRI, and
 * (the suite also runs under ASan) free what they allocated exactly once: the environment
 * loader of the appearance sheet used to free the decoded image twice when the environment
 * could not be built, and the sheet freed an uninitialised ap_maps when it stopped before its
 * first sample. Needs SPHEAR_BIN and the model file ($SPHEAR_MODEL); skips (77) without them. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "sp_file.h"
#include "sp_test.h"

static char dir[] = "/tmp/scene_cli_XXXXXX";
static char errtext[8192];

/* Runs the binary with args (a shell fragment), stderr kept in errtext; the exit code. */
static int run(const char *bin, const char *fmt, ...)
{
    char args[4096], cmd[8192], ep[1100];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    snprintf(ep, sizeof ep, "%s/err.txt", dir);
    snprintf(cmd, sizeof cmd, "'%s' %s >/dev/null 2>'%s'", bin, args, ep);
    int st = system(cmd);
    errtext[0] = 0;
    FILE *f = fopen(ep, "rb");
    if (f) {
        size_t n = fread(errtext, 1, sizeof errtext - 1, f);
        errtext[n] = 0;
        fclose(f);
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

int main(void)
{
    const char *bin = getenv("SPHEAR_BIN"), *mp = getenv("SPHEAR_MODEL");
    if (!bin || !mp || !sp_path_exists(mp)) {
        printf("SKIP: needs SPHEAR_BIN and the model file $SPHEAR_MODEL (run through ctest)\n");
        return 77;
    }
    REQUIRE(mkdtemp(dir), "mkdtemp");
    char bad[1100];
    snprintf(bad, sizeof bad, "%s/bad.exr", dir);
    FILE *f = fopen(bad, "wb");
    REQUIRE(f, "cannot write %s", bad);
    fputs("v/1\x01 this is not an OpenEXR file\n", f);
    fclose(f);

    int rc = run(bin, "appearance sheet --res 64 --spp 1 --hdri '%s' -o '%s/sheet.png'", bad, dir);
    printf("appearance sheet, corrupt HDRI: exit %d: %s", rc, errtext);
    CHECK(rc == 3, "exit %d, expected 3 (bad input)", rc);
    CHECK(strstr(errtext, "bad.exr") != NULL, "the message does not name the HDRI");
    CHECK(strstr(errtext, "ERROR: AddressSanitizer") == NULL, "ASan reported an error");

    rc = run(bin, "appearance sheet --res 64 --spp 1 --hdri no_such_world -o '%s/sheet.png'", dir);
    printf("appearance sheet, unknown HDRI: exit %d: %s", rc, errtext);
    CHECK(rc == 3, "exit %d, expected 3 (bad input)", rc);
    CHECK(strstr(errtext, "no_such_world") != NULL, "the message does not name the HDRI");

    rc = run(bin, "hair render --size 16 --spp 1 --hdri no_such_world -o '%s/hair.png'", dir);
    printf("hair render, unknown HDRI: exit %d: %s", rc, errtext);
    CHECK(rc == 3, "exit %d, expected 3 (bad input)", rc);
    CHECK(strstr(errtext, "no_such_world") != NULL, "the message does not name the HDRI");

    rc = run(bin, "hair render --size 16 --spp 1 --hdri '%s' -o '%s/hair.png'", bad, dir);
    printf("hair render, corrupt HDRI: exit %d: %s", rc, errtext);
    CHECK(rc == 3, "exit %d, expected 3 (bad input)", rc);

    /* a model file that is there but corrupt: an error naming it (exit 3), never a silent
     * fallback to the synthetic surface or an exit 1 */
    char badm[1100];
    snprintf(badm, sizeof badm, "%s/bad.safetensors", dir);
    f = fopen(badm, "wb");
    REQUIRE(f, "cannot write %s", badm);
    fputs("{\"not\": \"a model\"}\n", f);
    fclose(f);
    rc = run(bin, "appearance sheet --res 64 --spp 1 --model '%s' -o '%s/sheet.png'", badm, dir);
    printf("appearance sheet, corrupt model: exit %d: %s", rc, errtext);
    CHECK(rc == 3, "exit %d, expected 3 (bad input)", rc);
    CHECK(strstr(errtext, "bad.safetensors") != NULL, "the message does not name the model file");
    rc = run(bin, "hair render --size 16 --spp 1 --model '%s' -o '%s/hair.png'", badm, dir);
    printf("hair render, corrupt model: exit %d: %s", rc, errtext);
    CHECK(rc == 3, "exit %d, expected 3 (bad input)", rc);
    CHECK(strstr(errtext, "bad.safetensors") != NULL, "the message does not name the model file");
    rc = run(bin, "hair export --model '%s' -o '%s/x.hair'", badm, dir);
    printf("hair export, corrupt model: exit %d: %s", rc, errtext);
    CHECK(rc == 3, "exit %d, expected 3 (bad input)", rc);

    char cmd[2200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    return sp_test_result();
}
