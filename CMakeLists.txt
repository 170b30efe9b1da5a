# libvtm: vehicle thermal system simulation (sparse DAE, SUNDIALS IDAS + KLU).
#
# Targets (all optional parts are picked up by globbing, so a new source file, plugin,
# test or example needs no edit here; re-run `make` and CMake re-globs):
#   vtm            libvtm.so  (SOVERSION 0), exports only VTM_API symbols
#   vtm_static     libvtm.a   (same objects; the tests link it to reach vtm__* internals)
#   vtm_cli        build/cli/vtm                  from cli/*.c
#   plugin_<name>  build/plugins/<name>.so        from plugins/<name>/*.c
#   test_<name>    build/tests/test_<name>        from tests/test_<name>.c (cmocka)
#   example_<name> build/examples/<name>          from examples/<name>.c
#   floor_ring     build/bench/floor_ring         the hand-written IDAS benchmark floor (3N)
#   floor_ring1    build/bench/floor_ring1        the same with one flow unknown (N+1)
#   floor_fixed    build/bench/floor_fixed        the ring by hand-written implicit Euler, 1 kHz
#
# The usual entry point is the top-level Makefile (`make`, `make test`, ...).
cmake_minimum_required(VERSION 3.25)
project(vtm VERSION 0.1.0 DESCRIPTION "Vehicle thermal management simulation" LANGUAGES C)

# C11 with the GNU/POSIX extensions visible (-std=gnu11): the code uses POSIX calls
# (dlopen, clock_gettime, strdup) and M_PI without feature-test macros in every file.
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Fuzzing (tests/fuzz, `make fuzz`): with clang, the whole tree gets ASan + UBSan; the
# library and the harnesses also get libFuzzer's coverage (tests/fuzz/CMakeLists.txt), the
# plugins not: they are dlclose()d, and libFuzzer faults on a closed module's counters.
option(VTM_FUZZ "Build the libFuzzer harnesses of tests/fuzz (needs clang)" OFF)
if(VTM_FUZZ)
    if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "vtm: VTM_FUZZ needs clang (CC=clang), not ${CMAKE_C_COMPILER_ID}")
    endif()
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()

include(VtmDeps)       # vtm_klu, vtm_yaml, vtm_udunits, vtm_cmocka
include(VtmSundials)   # vtm_sundials (optimised static in _deps/sundials, else system)

# Re-configure when scripts/setup (re)builds the optimised SUNDIALS.
if(EXISTS "${VTM_SUNDIALS_ROOT}/.built-6.4.1")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${VTM_SUNDIALS_ROOT}/.built-6.4.1")
endif()

set(VTM_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_FULL_LIBDIR}/vtm/plugins")
# The library finds its plugins relative to itself (dladdr), so an installed tree can be
# moved or installed with `cmake --install --prefix`: these are the relative ways there.
file(RELATIVE_PATH VTM_PLUGIN_REL_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}" "${VTM_PLUGIN_INSTALL_DIR}")
file(RELATIVE_PATH VTM_PLUGIN_REL_BINDIR "${CMAKE_INSTALL_FULL_BINDIR}" "${VTM_PLUGIN_INSTALL_DIR}")
set(VTM_SUNDIALS_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/vtm/sundials")   # relative to prefix

# ---------------------------------------------------------------------------------------
# Library
# ---------------------------------------------------------------------------------------
file(GLOB VTM_LIB_SOURCES CONFIGURE_DEPENDS
     "${CMAKE_SOURCE_DIR}/libvtm/src/*.c"
     "${CMAKE_SOURCE_DIR}/libvtm/src/components/*.c")
file(GLOB VTM_PUBLIC_HEADERS CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/libvtm/include/vtm/*.h")

if(VTM_LIB_SOURCES)
    set(VTM_HAVE_LIB TRUE)

    # One set of objects, compiled once with -fPIC and hidden visibility, for both libraries.
    # The library media (data/media/*.csv) compiled in as text (cmake/VtmMedia.cmake).
    file(GLOB VTM_MEDIA_CSVS CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/data/media/*.csv")
    set(VTM_MEDIA_C "${CMAKE_BINARY_DIR}/generated/media_data.c")
    add_custom_command(OUTPUT "${VTM_MEDIA_C}"
        COMMAND "${CMAKE_COMMAND}" "-DMEDIA_DIR=${CMAKE_SOURCE_DIR}/data/media"
                "-DOUT=${VTM_MEDIA_C}" -P "${CMAKE_SOURCE_DIR}/cmake/VtmMedia.cmake"
        DEPENDS ${VTM_MEDIA_CSVS} "${CMAKE_SOURCE_DIR}/cmake/VtmMedia.cmake"
        COMMENT "Compiling data/media/*.csv into the library"
        VERBATIM)
    add_library(vtm_objects OBJECT ${VTM_LIB_SOURCES} "${VTM_MEDIA_C}")
    set_target_properties(vtm_objects PROPERTIES
        POSITION_INDEPENDENT_CODE ON
        C_VISIBILITY_PRESET hidden)
    target_compile_definitions(vtm_objects PRIVATE
        VTM_BUILDING
        VTM_PLUGIN_INSTALL_DIR="${VTM_PLUGIN_INSTALL_DIR}"
        VTM_PLUGIN_REL_LIBDIR="${VTM_PLUGIN_REL_LIBDIR}"
        VTM_PLUGIN_REL_BINDIR="${VTM_PLUGIN_REL_BINDIR}")
    target_include_directories(vtm_objects
        PUBLIC  "${CMAKE_SOURCE_DIR}/libvtm/include"
        PRIVATE "${CMAKE_SOURCE_DIR}/libvtm/src")
    # Usage requirements only (include dirs, definitions); objects are not linked.
    target_link_libraries(vtm_objects PRIVATE vtm_sundials vtm_klu vtm_yaml vtm_udunits vtm_gsl)

    set(_vtm_private_deps vtm_sundials vtm_klu vtm_yaml vtm_udunits vtm_gsl ${CMAKE_DL_LIBS} m)

    # UDUNITS-2's answers for the units of libvtm/src/units_cache.txt (units_cache.h): a
    # program made of the library's objects asks udunits for each, at build time.
    add_executable(units_cache_gen "${CMAKE_SOURCE_DIR}/libvtm/gen/units_cache_gen.c"
                   $<TARGET_OBJECTS:vtm_objects>)
    target_include_directories(units_cache_gen PRIVATE "${CMAKE_SOURCE_DIR}/libvtm/src"
                               "${CMAKE_SOURCE_DIR}/libvtm/include")
    target_link_libraries(units_cache_gen PRIVATE ${_vtm_private_deps})
    set_target_properties(units_cache_gen PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/generated")
    set(VTM_UNITS_CACHE_C "${CMAKE_BINARY_DIR}/generated/units_cache.c")
    add_custom_command(OUTPUT "${VTM_UNITS_CACHE_C}"
        COMMAND units_cache_gen "${CMAKE_SOURCE_DIR}/libvtm/src/units_cache.txt" "${VTM_UNITS_CACHE_C}"
        DEPENDS units_cache_gen "${CMAKE_SOURCE_DIR}/libvtm/src/units_cache.txt"
        COMMENT "Asking UDUNITS-2 for the units of libvtm/src/units_cache.txt"
        VERBATIM)
    add_library(vtm_cache_objects OBJECT "${VTM_UNITS_CACHE_C}")
    set_target_properties(vtm_cache_objects PROPERTIES
        POSITION_INDEPENDENT_CODE ON
        C_VISIBILITY_PRESET hidden)
    target_include_directories(vtm_cache_objects PRIVATE "${CMAKE_SOURCE_DIR}/libvtm/src")

    # Shared library. The static SUNDIALS goes inside it; --exclude-libs keeps those
    # symbols out of the dynamic symbol table, so a program that also loads another
    # SUNDIALS cannot get ours or clash with it.
    add_library(vtm SHARED $<TARGET_OBJECTS:vtm_objects> $<TARGET_OBJECTS:vtm_cache_objects>)
    set_target_properties(vtm PROPERTIES
        OUTPUT_NAME vtm
        VERSION ${PROJECT_VERSION}
        SOVERSION 0
        LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
    target_include_directories(vtm PUBLIC
        $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/libvtm/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(vtm PRIVATE ${_vtm_private_deps})
    target_link_options(vtm PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--no-undefined")

    # Static library: same objects. Its link dependencies differ between the build tree
    # (our INTERFACE targets) and an installed copy (the SUNDIALS archives installed under
    # lib/vtm/sundials, system libraries by full path).
    add_library(vtm_static STATIC $<TARGET_OBJECTS:vtm_objects> $<TARGET_OBJECTS:vtm_cache_objects>)
    set_target_properties(vtm_static PROPERTIES
        OUTPUT_NAME vtm
        ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
    target_include_directories(vtm_static PUBLIC
        $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/libvtm/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    foreach(_dep IN LISTS _vtm_private_deps)
        target_link_libraries(vtm_static PRIVATE $<BUILD_INTERFACE:${_dep}>)
    endforeach()
    set(_vtm_installed_deps "")
    foreach(_lib IN LISTS VTM_SUNDIALS_LIBRARIES)
        if(VTM_SUNDIALS_KIND STREQUAL "static")
            get_filename_component(_name "${_lib}" NAME)
            list(APPEND _vtm_installed_deps "$<INSTALL_PREFIX>/${VTM_SUNDIALS_INSTALL_DIR}/${_name}")
        else()
            list(APPEND _vtm_installed_deps "${_lib}")
        endif()
    endforeach()
    list(APPEND _vtm_installed_deps ${VTM_KLU_LIBRARY})
    foreach(_ss btf amd colamd suitesparseconfig)
        if(VTM_${_ss}_LIBRARY)
            list(APPEND _vtm_installed_deps "${VTM_${_ss}_LIBRARY}")
        endif()
    endforeach()
    list(APPEND _vtm_installed_deps "${VTM_YAML_LIBRARY}" "${VTM_UDUNITS_LIBRARY}" ${VTM_GSL_LIBRARIES}
         ${CMAKE_DL_LIBS} m)
    foreach(_dep IN LISTS _vtm_installed_deps)
        target_link_libraries(vtm_static INTERFACE $<INSTALL_INTERFACE:${_dep}>)
    endforeach()

    set_target_properties(vtm PROPERTIES EXPORT_NAME vtm)
    set_target_properties(vtm_static PROPERTIES EXPORT_NAME vtm_static)
else()
    set(VTM_HAVE_LIB FALSE)
    message(STATUS "vtm: no sources in libvtm/src yet; library, CLI, tests and examples skipped")
endif()

# ---------------------------------------------------------------------------------------
# Command-line program
# ---------------------------------------------------------------------------------------
file(GLOB VTM_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/cli/*.c")
if(VTM_HAVE_LIB AND VTM_CLI_SOURCES)
    add_executable(vtm_cli ${VTM_CLI_SOURCES})
    # Relative install RPATH: the installed vtm finds the installed libvtm.so wherever the
    # prefix is (also after `cmake --install --prefix`). The build tree RPATH is CMake's.
    file(RELATIVE_PATH _bin_to_lib "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}")
    set_target_properties(vtm_cli PROPERTIES
        OUTPUT_NAME vtm
        RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/cli"
        INSTALL_RPATH "$ORIGIN/${_bin_to_lib}")
    target_include_directories(vtm_cli PRIVATE "${CMAKE_SOURCE_DIR}/cli")
    target_link_libraries(vtm_cli PRIVATE vtm m)
endif()

# ---------------------------------------------------------------------------------------
# Plugins: plugins/<name>/*.c -> build/plugins/<name>.so
# ---------------------------------------------------------------------------------------
# Not linked to libvtm: a plugin gets the host's functions through the table handed to its
# entry point, so it loads into any program that embeds libvtm (shared or static).
file(GLOB _plugin_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/plugins/*")
set(VTM_PLUGIN_TARGETS "")
foreach(_dir IN LISTS _plugin_dirs)
    if(NOT IS_DIRECTORY "${_dir}")
        continue()
    endif()
    file(GLOB _srcs CONFIGURE_DEPENDS "${_dir}/*.c")
    if(NOT _srcs)
        continue()
    endif()
    get_filename_component(_name "${_dir}" NAME)
    add_library(plugin_${_name} MODULE ${_srcs})
    set_target_properties(plugin_${_name} PROPERTIES
        PREFIX ""
        OUTPUT_NAME "${_name}"
        C_VISIBILITY_PRESET hidden      # only VTM_PLUGIN_EXPORT (the entry point) is seen
        LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/plugins")
    target_include_directories(plugin_${_name} PRIVATE "${CMAKE_SOURCE_DIR}/libvtm/include" "${_dir}")
    target_link_libraries(plugin_${_name} PRIVATE m)
    list(APPEND VTM_PLUGIN_TARGETS plugin_${_name})
endforeach()

# ---------------------------------------------------------------------------------------
# Test fixtures: tests/fixtures/<name>.c -> build/tests/fixtures/<name>.so, plugins that
# misbehave on purpose (bad ABI, late registration, ...). Built like plugins, not installed.
# ---------------------------------------------------------------------------------------
file(GLOB _fixtures CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/fixtures/*.c")
foreach(_src IN LISTS _fixtures)
    get_filename_component(_name "${_src}" NAME_WE)
    add_library(fixture_${_name} MODULE "${_src}")
    set_target_properties(fixture_${_name} PROPERTIES
        PREFIX ""
        OUTPUT_NAME "${_name}"
        C_VISIBILITY_PRESET hidden
        LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests/fixtures")
    target_include_directories(fixture_${_name} PRIVATE "${CMAKE_SOURCE_DIR}/libvtm/include")
endforeach()

# ---------------------------------------------------------------------------------------
# Examples: examples/<name>.c -> build/examples/<name>, linked to libvtm.so
# ---------------------------------------------------------------------------------------
file(GLOB _examples CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/examples/*.c")
if(VTM_HAVE_LIB)
    foreach(_src IN LISTS _examples)
        get_filename_component(_name "${_src}" NAME_WE)
        add_executable(example_${_name} "${_src}")
        set_target_properties(example_${_name} PROPERTIES
            OUTPUT_NAME "${_name}"
            RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/examples")
        target_link_libraries(example_${_name} PRIVATE vtm m)
    endforeach()
endif()

# ---------------------------------------------------------------------------------------
# Benchmark floor: hand-written IDAS + KLU on the same SUNDIALS as libvtm
# ---------------------------------------------------------------------------------------
if(EXISTS "${CMAKE_SOURCE_DIR}/bench/floor_ring.c")
    add_executable(floor_ring "${CMAKE_SOURCE_DIR}/bench/floor_ring.c")
    set_target_properties(floor_ring PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
    target_link_libraries(floor_ring PRIVATE vtm_klu vtm_sundials m)
endif()
if(EXISTS "${CMAKE_SOURCE_DIR}/bench/floor_fixed.c")
    add_executable(floor_fixed "${CMAKE_SOURCE_DIR}/bench/floor_fixed.c")
    set_target_properties(floor_fixed PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
    target_link_libraries(floor_fixed PRIVATE vtm_klu vtm_sundials m)
endif()
if(EXISTS "${CMAKE_SOURCE_DIR}/bench/floor_ring1.c")
    add_executable(floor_ring1 "${CMAKE_SOURCE_DIR}/bench/floor_ring1.c")
    set_target_properties(floor_ring1 PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
    target_link_libraries(floor_ring1 PRIVATE vtm_klu vtm_sundials m)
endif()

# ---------------------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------------------
enable_testing()
set(VTM_TEST_ENV
    "VTM_BUILD_DIR=${CMAKE_BINARY_DIR}"
    "VTM_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    "VTM_PLUGIN_PATH=${CMAKE_BINARY_DIR}/plugins"
    "VTM_FIXTURE_DIR=${CMAKE_BINARY_DIR}/tests/fixtures"
    "VTM_EXAMPLE_DIR=${CMAKE_BINARY_DIR}/examples")
if(TARGET vtm_cli)
    list(APPEND VTM_TEST_ENV "VTM_EXE=$<TARGET_FILE:vtm_cli>")
endif()

# C unit tests: tests/test_<name>.c, linked with the static library so that they can
# call vtm__* internals (declared in libvtm/src headers).
file(GLOB _tests CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/test_*.c")
if(VTM_HAVE_LIB AND TARGET vtm_cmocka)
    foreach(_src IN LISTS _tests)
        get_filename_component(_name "${_src}" NAME_WE)
        add_executable(${_name} "${_src}")
        set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
        target_include_directories(${_name} PRIVATE "${CMAKE_SOURCE_DIR}/libvtm/src" "${CMAKE_SOURCE_DIR}/tests")
        target_link_libraries(${_name} PRIVATE vtm_static vtm_cmocka vtm_sundials vtm_klu m)
        add_test(NAME ${_name} COMMAND ${_name} WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}/tests")
        set_tests_properties(${_name} PROPERTIES ENVIRONMENT "${VTM_TEST_ENV}")
    endforeach()
endif()

# Shell tests: tests/<name>.sh, run with bash in the same environment. They also get the
# C flags of this build (VTM_C_FLAGS), so a sanitizer build can compile matching programs.
file(GLOB _shell_tests CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/*.sh")
if(VTM_HAVE_LIB)
    foreach(_src IN LISTS _shell_tests)
        get_filename_component(_name "${_src}" NAME_WE)
        add_test(NAME sh_${_name} COMMAND bash "${_src}" WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}/tests")
        set_tests_properties(sh_${_name} PROPERTIES ENVIRONMENT
            "${VTM_TEST_ENV};VTM_C_FLAGS=${CMAKE_C_FLAGS}")
    endforeach()
endif()

# Fuzz harnesses: replayed on their corpus by ctest, or libFuzzer fuzzers with VTM_FUZZ.
if(VTM_HAVE_LIB AND EXISTS "${CMAKE_SOURCE_DIR}/tests/fuzz/CMakeLists.txt")
    add_subdirectory(tests/fuzz)
endif()

# ---------------------------------------------------------------------------------------
# Install: headers, libraries, vtm, plugins, vtm.pc, CMake package vtm::vtm / vtm::vtm_static
# ---------------------------------------------------------------------------------------
if(VTM_HAVE_LIB)
    install(FILES ${VTM_PUBLIC_HEADERS} DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/vtm")
    install(TARGETS vtm vtm_static EXPORT vtmTargets
            LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
            ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
            RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
    # libvtm.a needs the SUNDIALS archives it was built against.
    if(VTM_SUNDIALS_KIND STREQUAL "static")
        install(FILES ${VTM_SUNDIALS_LIBRARIES} DESTINATION "${VTM_SUNDIALS_INSTALL_DIR}")
    endif()
    if(TARGET vtm_cli)
        install(TARGETS vtm_cli RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
    endif()

    # pkg-config. prefix is computed from the .pc file's own location so that the file is
    # right wherever the tree is installed (cmake --install --prefix, DESTDIR staging).
    file(RELATIVE_PATH VTM_PC_PREFIX_REL "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
    string(REGEX REPLACE "/$" "" VTM_PC_PREFIX_REL "${VTM_PC_PREFIX_REL}")
    set(VTM_PC_LIBS_PRIVATE "")
    foreach(_lib IN LISTS VTM_SUNDIALS_LIBRARIES)
        get_filename_component(_name "${_lib}" NAME_WE)
        string(REGEX REPLACE "^lib" "-l" _flag "${_name}")
        string(APPEND VTM_PC_LIBS_PRIVATE " ${_flag}")
    endforeach()
    if(VTM_SUNDIALS_KIND STREQUAL "static")
        set(VTM_PC_LIBS_PRIVATE "-L\${libdir}/vtm/sundials${VTM_PC_LIBS_PRIVATE}")
    endif()
    list(JOIN VTM_DEPS_LINK_FLAGS " " _deps_flags)
    string(STRIP "${VTM_PC_LIBS_PRIVATE} ${_deps_flags}" VTM_PC_LIBS_PRIVATE)
    configure_file("${CMAKE_SOURCE_DIR}/cmake/vtm.pc.in" "${CMAKE_BINARY_DIR}/vtm.pc" @ONLY)
    configure_file("${CMAKE_SOURCE_DIR}/cmake/vtm-static.pc.in" "${CMAKE_BINARY_DIR}/vtm-static.pc" @ONLY)
    install(FILES "${CMAKE_BINARY_DIR}/vtm.pc" "${CMAKE_BINARY_DIR}/vtm-static.pc"
            DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

    # CMake package: find_package(vtm) -> vtm::vtm, vtm::vtm_static
    set(VTM_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/vtm")
    install(EXPORT vtmTargets NAMESPACE vtm:: DESTINATION "${VTM_CMAKE_DIR}")
    configure_package_config_file("${CMAKE_SOURCE_DIR}/cmake/vtmConfig.cmake.in"
        "${CMAKE_BINARY_DIR}/vtmConfig.cmake" INSTALL_DESTINATION "${VTM_CMAKE_DIR}"
        PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
    write_basic_package_version_file("${CMAKE_BINARY_DIR}/vtmConfigVersion.cmake"
        VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
    install(FILES "${CMAKE_BINARY_DIR}/vtmConfig.cmake" "${CMAKE_BINARY_DIR}/vtmConfigVersion.cmake"
            DESTINATION "${VTM_CMAKE_DIR}")
endif()
foreach(_p IN LISTS VTM_PLUGIN_TARGETS)
    install(TARGETS ${_p} LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}/vtm/plugins")
endforeach()
