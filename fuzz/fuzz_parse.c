/* fuzz_parse.c - libFuzzer target: the model parser on arbitrary bytes.
 *
 * lg_system_load must return a status for any input (any status is fine)
 * and never crash, read out of bounds, leak or hit undefined behaviour:
 * the target is built with ASan + UBSan (cmake/LagrangeFuzz.cmake).  A
 * message, when there is one, is read in full so a string that is not
 * terminated shows up here.
 *
 *   build-fuzz/fuzz/fuzz_parse -max_total_time=60 corpus/ fuzz/seeds/
 */
#include "lagrange.h"

#include <stddef.h>
#include <stdint.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    lg_system *s = NULL;
    char *err = NULL;
    lg_status st = lg_system_load("fuzz.lgr", (const char *)data, size, &s, &err);
    if (err) {
        volatile size_t n = strlen(err); /* touches every byte of the message */
        (void)n;
    }
    if (st == LG_OK) {
        /* Names of a loaded model are strings the program prints. */
        for (int k = 0; k < lg_system_ncoords(s); k++) {
            volatile size_t n = strlen(lg_system_coord_name(s, k));
            (void)n;
        }
    }
    lg_string_free(err);
    lg_system_free(s);
    return 0;
}
