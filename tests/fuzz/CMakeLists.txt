# tests/fuzz: libFuzzer harnesses fuzz_<name>.c for the YAML reader and model stage, the CSV
# reader, the unit parser and the table reader (see tests/fuzz/README.md).
#
#   default build (any compiler): build/tests/fuzz/fuzz_<name> = harness + replay.c, and a
#       ctest fuzz_replay_<name> that runs it on corpus/<name>/ (known_failures.txt: inputs
#       found and not fixed yet, run in a child and reported, not failed)
#   -DVTM_FUZZ=ON with CC=clang: build-fuzz/tests/fuzz/fuzz_<name> = libFuzzer fuzzers with
#       ASan and UBSan (the flags are set for the whole tree in the top-level CMakeLists.txt)
set(VTM_FUZZ_HARNESSES yaml csv units table)
if(VTM_FUZZ)
    # coverage for libFuzzer in the library (not in the plugins: see the top-level file)
    target_compile_options(vtm_objects PRIVATE -fsanitize=fuzzer-no-link)
endif()
foreach(_h IN LISTS VTM_FUZZ_HARNESSES)
    set(_t fuzz_${_h})
    if(VTM_FUZZ)
        add_executable(${_t} "${CMAKE_CURRENT_SOURCE_DIR}/${_t}.c")
        target_compile_options(${_t} PRIVATE -fsanitize=fuzzer-no-link)
        target_link_options(${_t} PRIVATE -fsanitize=fuzzer)
    else()
        add_executable(${_t} "${CMAKE_CURRENT_SOURCE_DIR}/${_t}.c" "${CMAKE_CURRENT_SOURCE_DIR}/replay.c")
        add_test(NAME fuzz_replay_${_h}
                 COMMAND ${_t} --known "${CMAKE_CURRENT_SOURCE_DIR}/known_failures.txt"
                         "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_h}")
        set_tests_properties(fuzz_replay_${_h} PROPERTIES ENVIRONMENT "${VTM_TEST_ENV}")
    endif()
    set_target_properties(${_t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests/fuzz")
    target_include_directories(${_t} PRIVATE "${CMAKE_SOURCE_DIR}/libvtm/src")
    target_compile_definitions(${_t} PRIVATE VTM_FUZZ_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
    target_link_libraries(${_t} PRIVATE vtm_static vtm_yaml vtm_udunits m)
endforeach()
