# VtmSundials.cmake: choose the SUNDIALS that libvtm and the benchmark link, and expose it
# as the INTERFACE target `vtm_sundials`.
#
# Preferred: the optimised static build that scripts/setup installs in _deps/sundials
# (Release -O2, PIC, IDA/IDAS only, 64-bit sunindextype). Fallback: Debian's
# libsundials-dev (shared libraries, headers in /usr/include). Both are SUNDIALS 6.4.1 with
# 64-bit indices, so the same code compiles against either.
#
# The choice is made afresh at every configure (nothing is cached except the root), so a
# build tree configured before scripts/setup finished picks up _deps/sundials once it is
# there. To force the system copy: -DVTM_SUNDIALS_ROOT=none.
#
# Sets: VTM_SUNDIALS_KIND ("static" or "system"), VTM_SUNDIALS_LIBRARIES (full paths, in
# link order), VTM_SUNDIALS_INCLUDE_DIR.

set(VTM_SUNDIALS_ROOT "${CMAKE_SOURCE_DIR}/_deps/sundials" CACHE PATH
    "Prefix of an optimised static SUNDIALS 6.4.1 (from scripts/setup); 'none' to use the system one")

# Link order matters for static archives: a library before the ones it uses. Each 6.4.1
# package archive (libsundials_idas.a) already bundles the generic core, the serial
# N_Vector, the dense/band/sparse SUNMatrix and the Newton solver, so only
# sunlinsolklu is strictly needed on top; the others are listed so that nothing
# depends on that bundling (duplicate members are never pulled twice).
set(_vtm_sundials_components
    sundials_idas sundials_sunlinsolklu sundials_sunmatrixsparse
    sundials_nvecserial sundials_sunnonlinsolnewton sundials_generic)

set(VTM_SUNDIALS_KIND "")
set(VTM_SUNDIALS_LIBRARIES "")

# --- 1. the static build in VTM_SUNDIALS_ROOT ------------------------------------------
if(VTM_SUNDIALS_ROOT AND EXISTS "${VTM_SUNDIALS_ROOT}/include/idas/idas.h")
    set(_ok TRUE)
    set(_libs "")
    foreach(_c IN LISTS _vtm_sundials_components)
        find_library(_lib NAMES lib${_c}.a PATHS "${VTM_SUNDIALS_ROOT}/lib"
                     NO_DEFAULT_PATH NO_CACHE)
        if(_lib)
            list(APPEND _libs "${_lib}")
        elseif(_c STREQUAL "sundials_idas" OR _c STREQUAL "sundials_sunlinsolklu")
            set(_ok FALSE)
        endif()
        unset(_lib)
    endforeach()
    if(_ok)
        set(VTM_SUNDIALS_KIND static)
        set(VTM_SUNDIALS_INCLUDE_DIR "${VTM_SUNDIALS_ROOT}/include")
        set(VTM_SUNDIALS_LIBRARIES "${_libs}")
    else()
        message(WARNING "vtm: ${VTM_SUNDIALS_ROOT} is incomplete (no libsundials_idas.a or "
                        "libsundials_sunlinsolklu.a); using the system SUNDIALS")
    endif()
endif()

# --- 2. the system (Debian libsundials-dev) shared libraries ---------------------------
if(NOT VTM_SUNDIALS_KIND)
    find_path(_inc NAMES idas/idas.h NO_CACHE)
    set(_libs "")
    foreach(_c IN LISTS _vtm_sundials_components)
        find_library(_lib NAMES ${_c} NO_CACHE)
        if(_lib)
            list(APPEND _libs "${_lib}")
        elseif(_c STREQUAL "sundials_idas" OR _c STREQUAL "sundials_sunlinsolklu")
            message(FATAL_ERROR "vtm: no SUNDIALS found: neither ${VTM_SUNDIALS_ROOT} nor a "
                                "system lib${_c} (apt-get install libsundials-dev, or run scripts/setup)")
        endif()
        unset(_lib)
    endforeach()
    if(NOT _inc)
        message(FATAL_ERROR "vtm: SUNDIALS headers (idas/idas.h) not found")
    endif()
    set(VTM_SUNDIALS_KIND system)
    set(VTM_SUNDIALS_INCLUDE_DIR "${_inc}")
    set(VTM_SUNDIALS_LIBRARIES "${_libs}")
    unset(_inc)
endif()

# --- 3. check the headers we will compile with -----------------------------------------
# Both copies must agree with the libraries on sunindextype (SUNLinSol_KLU calls klu_l_*
# for 64-bit indices, klu_* for 32-bit; a mismatch corrupts memory silently).
file(STRINGS "${VTM_SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h" _idx
     REGEX "^#define SUNDIALS_INDEX_TYPE ")
file(STRINGS "${VTM_SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h" _ver
     REGEX "^#define SUNDIALS_VERSION ")
if(NOT _idx MATCHES "int64_t")
    message(FATAL_ERROR "vtm: ${VTM_SUNDIALS_INCLUDE_DIR}/sundials/sundials_config.h has "
                        "'${_idx}'; libvtm expects 64-bit sunindextype")
endif()
string(REGEX REPLACE ".*\"(.*)\".*" "\\1" VTM_SUNDIALS_VERSION "${_ver}")
unset(_idx)
unset(_ver)

if(VTM_SUNDIALS_KIND STREQUAL "static")
    message(STATUS "vtm: SUNDIALS ${VTM_SUNDIALS_VERSION}: optimised static build in ${VTM_SUNDIALS_ROOT}")
else()
    message(STATUS "vtm: SUNDIALS ${VTM_SUNDIALS_VERSION}: system shared libraries "
                   "(Debian libsundials-dev, unoptimised; run scripts/setup for the fast build)")
endif()

# --- 4. the targets --------------------------------------------------------------------
# One IMPORTED target per library, with its own dependencies, so that CMake orders the
# link line correctly (a static archive before what it needs: sunlinsolklu before KLU)
# whatever order a consumer lists vtm_sundials and vtm_klu in.
set(_targets "")
foreach(_lib IN LISTS VTM_SUNDIALS_LIBRARIES)
    get_filename_component(_name "${_lib}" NAME_WE)
    string(REGEX REPLACE "^lib" "" _name "${_name}")
    set(_t vtm_sundials_${_name})
    add_library(${_t} UNKNOWN IMPORTED)
    set_target_properties(${_t} PROPERTIES IMPORTED_LOCATION "${_lib}")
    list(APPEND _targets ${_t})
endforeach()
if(TARGET vtm_sundials_sundials_sunlinsolklu)
    set_property(TARGET vtm_sundials_sundials_sunlinsolklu APPEND PROPERTY INTERFACE_LINK_LIBRARIES vtm_klu)
endif()
foreach(_t IN LISTS _targets)
    if(NOT _t STREQUAL "vtm_sundials_sundials_generic" AND TARGET vtm_sundials_sundials_generic)
        set_property(TARGET ${_t} APPEND PROPERTY INTERFACE_LINK_LIBRARIES vtm_sundials_sundials_generic)
    endif()
    set_property(TARGET ${_t} APPEND PROPERTY INTERFACE_LINK_LIBRARIES m)
endforeach()

add_library(vtm_sundials INTERFACE)
# The system /usr/include holds a second copy of the SUNDIALS headers. Plain -I dirs are
# searched before the compiler's system dirs, so this -I (BEFORE, not SYSTEM) wins as long
# as nobody adds -I/usr/include explicitly. For the system kind /usr/include is an implicit
# dir and CMake drops it from the command line, which is what we want.
target_include_directories(vtm_sundials BEFORE INTERFACE "${VTM_SUNDIALS_INCLUDE_DIR}")
target_link_libraries(vtm_sundials INTERFACE ${_targets} vtm_klu)
# Lets code report which SUNDIALS it was built with (e.g. in `vtm --version`).
if(VTM_SUNDIALS_KIND STREQUAL "static")
    target_compile_definitions(vtm_sundials INTERFACE VTM_SUNDIALS_OPTIMISED=1)
else()
    target_compile_definitions(vtm_sundials INTERFACE VTM_SUNDIALS_OPTIMISED=0)
endif()
unset(_targets)
