/* The JSON writer's output parses back (cJSON) to the values written, with fixed-precision
 * numbers, escapes, nesting and one spelling of zero. */
#include <cJSON.h>
#include <math.h>
#include <string.h>

#include "jw.h"
#include "sp_test.h"

int main(void)
{
    jw w;
    jw_init(&w);
    jw_obj_begin(&w);
    jw_key(&w, "s");
    jw_str(&w, "a\"b\\c\n\x01");
    jw_key(&w, "n");
    jw_num(&w, 3.14159, 3);
    jw_key(&w, "negzero");
    jw_num(&w, -0.0001, 2);
    jw_key(&w, "nan");
    jw_num(&w, NAN, 2);
    jw_key(&w, "i");
    jw_int(&w, -42);
    jw_key(&w, "arr");
    float v[3] = {1, 2.5f, -3};
    jw_num_array(&w, v, 3, 1);
    jw_key(&w, "nested");
    jw_arr_begin(&w);
    jw_obj_begin(&w);
    jw_key(&w, "b");
    jw_bool(&w, 1);
    jw_obj_end(&w);
    jw_obj_begin(&w);
    jw_obj_end(&w);
    jw_null(&w);
    jw_arr_end(&w);
    jw_obj_end(&w);
    REQUIRE(jw_ok(&w), "allocation failed");
    printf("%s\n", w.buf);
    cJSON *j = cJSON_Parse(w.buf);
    REQUIRE(j, "output does not parse: %s", w.buf);
    CHECK(!strcmp(cJSON_GetObjectItem(j, "s")->valuestring, "a\"b\\c\n\x01"), "string round trip");
    CHECK(fabs(cJSON_GetObjectItem(j, "n")->valuedouble - 3.142) < 1e-12, "fixed precision");
    CHECK(strstr(w.buf, "\"negzero\":0.00") != NULL, "negative zero printed as 0.00");
    CHECK(cJSON_IsNull(cJSON_GetObjectItem(j, "nan")), "NaN becomes null");
    CHECK(cJSON_GetObjectItem(j, "i")->valuedouble == -42, "int");
    CHECK(cJSON_GetArraySize(cJSON_GetObjectItem(j, "arr")) == 3, "array size");
    CHECK(cJSON_GetArrayItem(cJSON_GetObjectItem(j, "arr"), 1)->valuedouble == 2.5, "array item");
    cJSON *nest = cJSON_GetObjectItem(j, "nested");
    CHECK(cJSON_GetArraySize(nest) == 3, "nested size");
    CHECK(cJSON_IsTrue(cJSON_GetObjectItem(cJSON_GetArrayItem(nest, 0), "b")), "nested bool");
    cJSON_Delete(j);
    jw_free(&w);
    return sp_test_result();
}
