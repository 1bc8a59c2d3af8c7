/* state.h - the NAME=VALUE lists of --at and --about as a state.
 *
 * Prefix cli_.  cli_parse_state fills a cli_state the caller frees with
 * cli_state_free (also after a failure, which is reported and leaves
 * nothing to free).
 */
#ifndef LG_CLI_STATE_H
#define LG_CLI_STATE_H

#include "lagrange.h"

#include <stdbool.h>

typedef struct cli_state { /* a state from --at or --about */
    double *q, *v, t;
} cli_state;

/* What a NAME=VALUE list may name. */
typedef enum cli_state_kind {
    CLI_STATE_Q,   /* coordinates */
    CLI_STATE_QV,  /* coordinates and velocities (--about: a steady motion) */
    CLI_STATE_FULL /* coordinates, velocities and t (--at) */
} cli_state_kind;

/* Parses "q1=0.1,q1'=2,t=0.5" (what `kind` allows). */
int cli_parse_state(const lg_system *s, const char *text, cli_state_kind kind, cli_state *out);
void cli_state_free(cli_state *st);
#endif
