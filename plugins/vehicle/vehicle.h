/*
 * vehicle.h -- what the types of the vehicle plugin share: the host table
 * (set once in vtm_plugin_init, plugin.c), the mode helpers, and the types.
 */
#ifndef VTM_VEHICLE_H
#define VTM_VEHICLE_H

#include "vtm/vtm_plugin.h"

/* The host's function table. */
extern const vtm_api *vtm_veh_api;
#define api vtm_veh_api

/* A root function exactly at zero, reported on the side of the current mode:
 * IDAS ignores a function that is zero where it (re)starts. */
static inline double vtm_veh_tie(double g, int side) { return g != 0 ? g : side * 1e-30; }

/* Store a mode chosen at an event; 1 if it changed (what `event` returns). */
static inline int vtm_veh_set_mode(int *mode, int m)
{
    if (*mode == m)
        return 0;
    *mode = m;
    return 1;
}

extern const vtm_type vtm_veh_type_vehicle;
extern const vtm_type vtm_veh_type_driver;
extern const vtm_type vtm_veh_type_gearbox;
extern const vtm_type vtm_veh_type_final_drive;
extern const vtm_type vtm_veh_type_shift_schedule;
extern const vtm_type vtm_veh_type_retarder;
extern const vtm_type vtm_veh_type_clutch;

#endif
