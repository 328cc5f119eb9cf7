/* sp_test: a minimal test harness. CHECK records a failure and goes on; REQUIRE stops the
 * test. main() returns sp_test_result(). Tests print the figures they measure. */
#ifndef SP_TEST_H
#define SP_TEST_H

#include <stdio.h>
#include <stdlib.h>

static int sp_test_failures = 0;

#define CHECK(cond, ...)                                                                 \
    do {                                                                                 \
        if (!(cond)) {                                                                   \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond);     \
            fprintf(stderr, __VA_ARGS__);                                                \
            fputc('\n', stderr);                                                         \
            sp_test_failures++;                                                          \
        }                                                                                \
    } while (0)

#define REQUIRE(cond, ...)                                                               \
    do {                                                                                 \
        if (!(cond)) {                                                                   \
            fprintf(stderr, "%s:%d: REQUIRE failed: %s: ", __FILE__, __LINE__, #cond);   \
            fprintf(stderr, __VA_ARGS__);                                                \
            fputc('\n', stderr);                                                         \
            exit(1);                                                                     \
        }                                                                                \
    } while (0)

static inline int sp_test_result(void)
{
    if (sp_test_failures) fprintf(stderr, "%d check(s) failed\n", sp_test_failures);
    return sp_test_failures ? 1 : 0;
}

/* Environment variable or a fallback. */
static inline const char *sp_test_env(const char *name, const char *fallback)
{
    const char *v = getenv(name);
    return (v && *v) ? v : fallback;
}

/* The value of an environment variable ctest sets for every test (tests/CMakeLists.txt:
 * SPHEAR_SOURCE_DIR, SPHEAR_BIN, SPHEAR_MODEL, ...). Without it (the test run by hand, outside
 * ctest) the test is skipped with ctest's skip code 77, never given a compiled-in path. */
static inline const char *sp_test_need_env(const char *name)
{
    const char *v = getenv(name);
    if (v && *v) return v;
    printf("SKIP: $%s is not set (run the test through ctest, which sets it)\n", name);
    exit(77);
}

#endif
