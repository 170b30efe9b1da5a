/*
 * plugin.c -- the vehicle plugin's entry point: registers its types
 * (vehicle.c, driver.c, gearbox.c, shift.c, clutch.c,
 * retarder.c) through the host table.
 */
#include <stddef.h>

#include "vehicle.h"

const vtm_api *vtm_veh_api;

VTM_PLUGIN_DECLARE_ABI;

VTM_PLUGIN_EXPORT int vtm_plugin_init(vtm_registry *reg, const vtm_api *host, size_t host_size)
{
    /* a host older than this plugin lacks functions we call */
    if (host->abi_version != VTM_ABI_VERSION || !VTM_API_HAS(host, host_size, require_unit))
        return 7; /* VTM_EPLUGIN */
    vtm_veh_api = host;
    const vtm_type *types[] = {&vtm_veh_type_vehicle, &vtm_veh_type_driver, &vtm_veh_type_gearbox,
                                &vtm_veh_type_final_drive, &vtm_veh_type_shift_schedule,
                                &vtm_veh_type_retarder, &vtm_veh_type_clutch};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        int st = host->register_type(reg, types[i]);
        if (st)
            return st;
    }
    return 0;
}
