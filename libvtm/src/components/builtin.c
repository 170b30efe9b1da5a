/*
 * builtin.c -- the list of built-in component types, registered through the
 * same host table a plugin receives (after Lua's linit.c).
 */
#include "comp.h"

const vtm_api *vtm__api;

#define BUILTIN_TYPES(X)                                                                     \
    X(volume) X(boundary) X(thermal_mass) X(fixed_temperature) X(resistance) X(pump) X(fan)  \
    X(flow_source)                                                                           \
    X(valve) X(thermostat) X(heat_exchanger) X(conductor) X(heat_source) X(lookup) X(pi)     \
    X(max) X(min) X(sum) X(gain) X(lag) X(switch) X(product) \
    X(quotient) X(clamp) X(dead_band) X(select) X(rate_limiter) X(fan_clutch) \
    X(relief_valve)

#define DECLARE(n) extern const vtm_type vtm__type_##n;
BUILTIN_TYPES(DECLARE)
#undef DECLARE

int vtm__register_builtins(vtm_registry *reg, const vtm_api *host, size_t size);

int vtm__register_builtins(vtm_registry *reg, const vtm_api *host, size_t size)
{
    static const vtm_type *const types[] = {
#define ENTRY(n) &vtm__type_##n,
        BUILTIN_TYPES(ENTRY)
#undef ENTRY
    };
    (void)size;
    vtm__api = host;
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        int st = host->register_type(reg, types[i]);
        if (st)
            return st;
    }
    return 0;
}
