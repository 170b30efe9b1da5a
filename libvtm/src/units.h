/*
 * units.h -- the parts of units.c that internal.h does not declare.
 *
 * The quantity parser itself (vtm__quantity, vtm__is_number, vtm__unit_si,
 * vtm__unit_converter) is declared in internal.h; this header adds the
 * context's unit-system lifetime and a dimension check for signals.
 */
#ifndef VTM_UNITS_H
#define VTM_UNITS_H

#include "internal.h"

/* Free the context's UDUNITS-2 unit system (loaded lazily by the first call
 * that needs it) and set ctx->units to NULL. Accepts NULL and a context
 * whose units were never loaded. Called by vtm_ctx_free. */
void vtm__units_free(vtm_ctx *ctx);

/* Load the unit system now (model loading does, first) unless the cache of its
 * answers (units_cache.h) is valid, when the database is read only on the
 * first unit the cache does not hold: VTM_ENOMEM when memory ran out reading
 * the database, else VTM_OK -- any other failure (and running out of memory
 * in a later load) is reported by the first quantity that needs a unit. */
vtm_status vtm__units_prepare(vtm_ctx *ctx);

/* Do units `a` and `b` measure the same thing, so that a value in one can be
 * converted into the other ("rad/s" and "rpm": yes; "K" and "degC": yes;
 * "W" and "W/K": no)? Angles count as a dimension here, on both sides:
 * "rad/s" and "1/s" (or "Hz") are NOT compatible, since udunits would
 * convert 1 Hz into 1 rad/s, not 2*pi rad/s. SI names made by units.c are
 * canonical (one per dimension), so for two of those this is strcmp; a unit
 * declared by hand may be spelled otherwise ("N*m" is "J").
 * Returns 1 (yes), 0 (no) or -1 when a unit does not parse (msg says why). */
int vtm__unit_compatible(vtm_ctx *ctx, const char *a, const char *b, char *msg, size_t msgsize);

/* The cache's maker (libvtm/gen/units_cache_gen.c) and its test. */
#include "units_cache.h"
/* text's entry as udunits answers it (cached = 0: always; 1: the cache first); its SI
 * name into si ("" for a unit with another basic unit). 0, or -1 (msg says why). */
int vtm__units_answer(vtm_ctx *ctx, const char *text, int cached, vtm__cached_unit *out,
                      char *si, size_t si_size, char *msg, size_t msgsize);
/* The readable SI names units.c produces, i = 0.. until NULL. */
const char *vtm__units_named(int i);
/* v in `from` converted into `to` (same dimension) as ut_get_converter would. */
double vtm__units_convert(const vtm__cached_unit *from, const vtm__cached_unit *to, double v);
/* The cache's entry for text, or NULL (not held, or the cache is not valid here). */
const vtm__cached_unit *vtm__units_cached(vtm_ctx *ctx, const char *text);

#endif /* VTM_UNITS_H */
