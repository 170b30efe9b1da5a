# VtmDeps.cmake: the third-party libraries other than SUNDIALS, as INTERFACE targets.
#
#   vtm_klu      KLU + AMD, COLAMD, BTF, SuiteSparse_config   (libsuitesparse-dev)
#   vtm_yaml     libyaml                                      (libyaml-dev)
#   vtm_udunits  UDUNITS-2                                    (libudunits2-dev)
#   vtm_gsl      GSL, through pkg-config `gsl`                (libgsl-dev)
#   vtm_cmocka   cmocka, only needed for the tests            (libcmocka-dev)
#
# Each is looked up by name; Debian keeps the headers in /usr/include, except KLU's in
# /usr/include/suitesparse. VTM_DEPS_LINK_FLAGS collects the -l flags for vtm.pc.

set(VTM_DEPS_LINK_FLAGS "")

# KLU and the SuiteSparse pieces it calls. libklu.so records the others as NEEDED, but
# listing them keeps a static link (libvtm.a users) working too.
find_path(VTM_KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse)
find_library(VTM_KLU_LIBRARY klu)
if(NOT VTM_KLU_INCLUDE_DIR OR NOT VTM_KLU_LIBRARY)
    message(FATAL_ERROR "vtm: KLU not found (apt-get install libsuitesparse-dev)")
endif()
add_library(vtm_klu INTERFACE)
target_include_directories(vtm_klu INTERFACE "${VTM_KLU_INCLUDE_DIR}")
target_link_libraries(vtm_klu INTERFACE "${VTM_KLU_LIBRARY}")
list(APPEND VTM_DEPS_LINK_FLAGS -lklu)
foreach(_ss btf amd colamd suitesparseconfig)
    find_library(VTM_${_ss}_LIBRARY ${_ss})
    if(VTM_${_ss}_LIBRARY)
        target_link_libraries(vtm_klu INTERFACE "${VTM_${_ss}_LIBRARY}")
        list(APPEND VTM_DEPS_LINK_FLAGS -l${_ss})
    endif()
endforeach()

# libyaml
find_path(VTM_YAML_INCLUDE_DIR yaml.h)
find_library(VTM_YAML_LIBRARY yaml)
if(NOT VTM_YAML_INCLUDE_DIR OR NOT VTM_YAML_LIBRARY)
    message(FATAL_ERROR "vtm: libyaml not found (apt-get install libyaml-dev)")
endif()
add_library(vtm_yaml INTERFACE)
target_include_directories(vtm_yaml INTERFACE "${VTM_YAML_INCLUDE_DIR}")
target_link_libraries(vtm_yaml INTERFACE "${VTM_YAML_LIBRARY}")
list(APPEND VTM_DEPS_LINK_FLAGS -lyaml)

# UDUNITS-2: Debian installs /usr/include/udunits2.h; other distributions use
# /usr/include/udunits2/udunits2.h. Either way the code writes #include <udunits2.h>.
find_path(VTM_UDUNITS_INCLUDE_DIR udunits2.h PATH_SUFFIXES udunits2)
find_library(VTM_UDUNITS_LIBRARY udunits2)
if(NOT VTM_UDUNITS_INCLUDE_DIR OR NOT VTM_UDUNITS_LIBRARY)
    message(FATAL_ERROR "vtm: UDUNITS-2 not found (apt-get install libudunits2-dev)")
endif()
add_library(vtm_udunits INTERFACE)
target_include_directories(vtm_udunits INTERFACE "${VTM_UDUNITS_INCLUDE_DIR}")
target_link_libraries(vtm_udunits INTERFACE "${VTM_UDUNITS_LIBRARY}")
list(APPEND VTM_DEPS_LINK_FLAGS -ludunits2)

# GSL: the trust-region nonlinear least squares of `vtm calibrate` (lsq.c). Through
# pkg-config, which also names the CBLAS it links (-lgsl -lgslcblas).
find_package(PkgConfig REQUIRED)
pkg_check_modules(VTM_GSL REQUIRED IMPORTED_TARGET gsl)
add_library(vtm_gsl INTERFACE)
target_link_libraries(vtm_gsl INTERFACE PkgConfig::VTM_GSL)
set(VTM_GSL_LIBRARIES ${VTM_GSL_LINK_LIBRARIES})
list(APPEND VTM_DEPS_LINK_FLAGS ${VTM_GSL_LDFLAGS})

list(APPEND VTM_DEPS_LINK_FLAGS -ldl -lm)

# cmocka (tests only, so not fatal)
find_path(VTM_CMOCKA_INCLUDE_DIR cmocka.h)
find_library(VTM_CMOCKA_LIBRARY cmocka)
if(VTM_CMOCKA_INCLUDE_DIR AND VTM_CMOCKA_LIBRARY)
    add_library(vtm_cmocka INTERFACE)
    target_include_directories(vtm_cmocka INTERFACE "${VTM_CMOCKA_INCLUDE_DIR}")
    target_link_libraries(vtm_cmocka INTERFACE "${VTM_CMOCKA_LIBRARY}")
else()
    message(STATUS "vtm: cmocka not found; C unit tests disabled (apt-get install libcmocka-dev)")
endif()
