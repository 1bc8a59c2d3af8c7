/* api_version.c - the library's version at run time (lagrange.h). */
#include "api/api.h"

const char *lg_version(void) { return LAGRANGE_VERSION; }
