/* The shard writer produces a valid ustar archive: every member's header checksum is right,
 * names and sizes read back, contents are byte-identical, the archive ends with two zero
 * blocks, and an aborted shard leaves no file. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"
#include "sp_test.h"
#include "tarw.h"

int main(void)
{
    const char *path = "test_tar_out.tar";
    sp_err err;
    remove(path);
    tarw *t = tarw_open(path, &err);
    REQUIRE(t, "%s", err.msg);
    char big[1500];
    for (int i = 0; i < (int)sizeof big; i++) big[i] = (char)(i * 7);
    REQUIRE(tarw_add(t, "000001.json", "{\"a\":1}", 7, &err) == 0, "%s", err.msg);
    REQUIRE(tarw_add(t, "000001.bin", big, sizeof big, &err) == 0, "%s", err.msg);
    CHECK(!sp_path_exists(path), "the shard must not appear before it is closed");
    REQUIRE(tarw_close(t, &err) == 0, "%s", err.msg);

    char *data;
    size_t len;
    REQUIRE(sp_file_read_all(path, &data, &len, &err) == 0, "%s", err.msg);
    CHECK(len % 512 == 0, "size %zu is a multiple of 512", len);
    size_t off = 0;
    const char *names[2] = {"000001.json", "000001.bin"};
    size_t sizes[2] = {7, sizeof big};
    for (int m = 0; m < 2; m++) {
        REQUIRE(off + 512 <= len, "truncated");
        unsigned char *h = (unsigned char *)data + off;
        unsigned sum = 0;
        for (int i = 0; i < 512; i++) sum += (i >= 148 && i < 156) ? ' ' : h[i];
        CHECK(strtoul((char *)h + 148, NULL, 8) == sum, "member %d checksum", m);
        CHECK(!strcmp((char *)h, names[m]), "member %d name %s", m, (char *)h);
        size_t sz = strtoul((char *)h + 124, NULL, 8);
        CHECK(sz == sizes[m], "member %d size %zu", m, sz);
        CHECK(!memcmp(h + 257, "ustar", 5), "ustar magic");
        const char *body = data + off + 512;
        if (m == 1) CHECK(!memcmp(body, big, sizeof big), "content");
        off += 512 + (sz + 511) / 512 * 512;
    }
    CHECK(off + 1024 == len, "two zero blocks at the end (off %zu len %zu)", off, len);
    for (size_t i = off; i < len; i++)
        if (data[i]) { CHECK(0, "end blocks not zero"); break; }
    free(data);

    t = tarw_open("test_tar_abort.tar", &err);
    REQUIRE(t, "%s", err.msg);
    tarw_add(t, "x", "y", 1, &err);
    tarw_abort(t);
    CHECK(!sp_path_exists("test_tar_abort.tar"), "aborted shard left a file");
    remove(path);
    return sp_test_result();
}
