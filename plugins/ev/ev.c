/*
 * ev -- a libvtm plugin: the parts of an electric vehicle's powertrain and
 * thermal system (seed 003, Dallara / Modelon): battery, motor with inverter,
 * chiller, 4-way valve and the controller that picks the cooling loop
 * configuration. Load it with `plugins: [ev]`.
 */
#include "ev.h"

const vtm_api *ev_api;

VTM_PLUGIN_DECLARE_ABI;

VTM_PLUGIN_EXPORT int vtm_plugin_init(vtm_registry *reg, const vtm_api *host, size_t host_size)
{
    if (host->abi_version != VTM_ABI_VERSION || !VTM_API_HAS(host, host_size, require_unit))
        return 7; /* VTM_EPLUGIN: a host older than this plugin lacks functions we call */
    api = host;
    const vtm_type *types[] = {&ev_type_battery, &ev_type_motor, &ev_type_chiller,
                               &ev_type_valve4, &ev_type_cooling_config};
    for (size_t i = 0; i < sizeof types / sizeof *types; i++) {
        int st = api->register_type(reg, types[i]);
        if (st)
            return st;
    }
    return 0;
}
