/* test_toml_regress: replays every input kept in tests/toml/regress/ (crashes the fuzzer found,
 * and hand-made hostile inputs) through the parser and the recipe loader, in the normal and
 * sanitizer builds. Each must either parse or fail with a "name:line:col: " message: never
 * crash, hang or leak (the sanitizer build checks the last two). */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "recipe.h"
#include "sp_file.h"
#include "sp_test.h"
#include "toml.h"

static int has_position(const char *msg, const char *name)
{
    size_t n = strlen(name);
    int line, col;
    if (strncmp(msg, name, n) || msg[n] != ':') return 0;
    return sscanf(msg + n, ":%d:%d:", &line, &col) == 2 && line >= 1 && col >= 1;
}

int main(void)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/tests/toml/regress", sp_test_need_env("SPHEAR_SOURCE_DIR"));
    DIR *d = opendir(dir);
    REQUIRE(d, "cannot open %s", dir);
    FILE *null = fopen("/dev/null", "w");
    REQUIRE(null, "/dev/null");
    int n = 0, parsed = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char path[2048];
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= (int)sizeof path) continue;
        char *text;
        size_t len;
        sp_err err;
        REQUIRE(sp_file_read_all(path, &text, &len, &err) == 0, "%s", err.msg);
        n++;
        tml_doc *doc;
        if (tml_parse(text, len, "in", &doc, &err) == 0) {
            parsed++;
            tml_write_tagged_json(doc, null);
            tml_free(doc);
        } else {
            CHECK(has_position(err.msg, "in"), "%s: error without line:col: %s", e->d_name, err.msg);
        }
        rcp_recipe *r;
        if (rcp_load_string(text, len, "in.toml", "/nonexistent", NULL, 0, &r, &err) == 0) rcp_free(r);
        else CHECK(!strncmp(err.msg, "in.toml", 7), "%s: recipe error without file: %s", e->d_name, err.msg);
        free(text);
    }
    closedir(d);
    fclose(null);
    printf("regress: %d inputs replayed, %d parse as TOML\n", n, parsed);
    CHECK(n >= 1, "no regression inputs in %s", dir);
    return sp_test_result();
}
