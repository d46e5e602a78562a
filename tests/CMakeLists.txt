find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module; each module's folder adds its own sources.
function(floc_add_test_program name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main floc_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
  # GoogleTest's header, which every test file includes, parsed once per program instead
  # of once per file (docs/ci-time.md).
  target_precompile_headers(${name} PRIVATE <gtest/gtest.h>)
  target_compile_definitions(${name} PRIVATE
    FLOC_SOURCE_DIR="${CMAKE_SOURCE_DIR}" FLOC_BINARY_DIR="${CMAKE_BINARY_DIR}"
    FLOC_EXE="$<TARGET_FILE:floc>")
  # Tests whose names contain GLTest need EGL: their label is gl (the others' is the program),
  # so `ctest -LE gl` (or `ctest -E GLTest`) skips them on a machine without EGL. (One label
  # each: gtest_discover_tests cannot pass a list of labels.)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "*GLTest*" PROPERTIES LABELS gl)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-*GLTest*"
                       PROPERTIES LABELS ${name})
endfunction()

foreach(module sim scene io analysis plot render record pipeline app serve experiment)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# An installed floc (cmake --install, cpack -G DEB) runs from anywhere; needs EGL.
add_test(NAME InstallGLTest.InstalledFlocRunsAnywhereAndPackages
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(InstallGLTest.InstalledFlocRunsAnywhereAndPackages PROPERTIES LABELS gl
                     TIMEOUT 300)

# The baseline binary on older x86-64 CPUs (qemu-user): same numbers under AVX2 and without
# (a FLOC_ARCH=native build runs only here); the simulation cross-compiled for aarch64 and
# run there: the same bits.
if(FLOC_X86)
  add_test(NAME Portability.Aarch64BuildGivesTheSameBits
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/portability/aarch64_test.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/test-scratch/aarch64)
  set_tests_properties(Portability.Aarch64BuildGivesTheSameBits PROPERTIES
                       LABELS portability TIMEOUT 600)
endif()
if(FLOC_X86 AND FLOC_ARCH STREQUAL "x86-64-v2")
  add_test(NAME Portability.QemuHaswellAndNehalemGiveTheSameNumbers
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/portability/qemu_test.sh $<TARGET_FILE:floc>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch/qemu)
  set_tests_properties(Portability.QemuHaswellAndNehalemGiveTheSameNumbers PROPERTIES
                       LABELS portability TIMEOUT 300)
endif()

# The fuzz targets' seed corpora and past findings, replayed (tests/fuzz; scripts/fuzz fuzzes).
set(FLOC_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
add_executable(replay_scene ${FLOC_FUZZ_DIR}/fuzz_scene.cpp ${FLOC_FUZZ_DIR}/replay_main.cpp)
target_link_libraries(replay_scene PRIVATE floc_scene)
foreach(format scene xyz lammps h5md)
  if(NOT format STREQUAL scene)
    add_executable(replay_${format} ${FLOC_FUZZ_DIR}/fuzz_trajectory.cpp
                                    ${FLOC_FUZZ_DIR}/replay_main.cpp)
    target_compile_definitions(replay_${format} PRIVATE FLOC_FUZZ_FORMAT="${format}")
    target_link_libraries(replay_${format} PRIVATE floc_io)
  endif()
  add_test(NAME FuzzReplay.${format}
           COMMAND replay_${format} ${FLOC_FUZZ_DIR}/corpus/${format}
                   ${FLOC_FUZZ_DIR}/regressions/${format})
  set_tests_properties(FuzzReplay.${format} PROPERTIES LABELS fuzz)
endforeach()
add_executable(replay_http ${FLOC_FUZZ_DIR}/fuzz_http.cpp ${FLOC_FUZZ_DIR}/replay_main.cpp)
target_link_libraries(replay_http PRIVATE floc_serve nlohmann_json::nlohmann_json)
target_include_directories(replay_http PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(replay_http PRIVATE FLOC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME FuzzReplay.http COMMAND replay_http ${FLOC_FUZZ_DIR}/corpus/http
                                      ${FLOC_FUZZ_DIR}/regressions/http)
set_tests_properties(FuzzReplay.http PROPERTIES LABELS fuzz)
target_compile_definitions(replay_h5md PRIVATE FLOC_FUZZ_H5MD=1)
target_include_directories(replay_h5md PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(replay_h5md PRIVATE ${HDF5_C_LIBRARIES})

# Write failures (ulimit -f: EFBIG, the path of a full disk) in the movie, PNG frames, a
# trajectory and a resume: exit 1, one line naming the file, the checkpoint intact. EGL.
add_test(NAME FaultGLTest.WriteFailuresStopCleanlyAndKeepTheCheckpoint
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/faults/fault_test.sh $<TARGET_FILE:floc>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-scratch/faults)
set_tests_properties(FaultGLTest.WriteFailuresStopCleanlyAndKeepTheCheckpoint PROPERTIES
                     LABELS gl TIMEOUT 900)  # minutes under ASan + coverage (the clang stage)

# The layers of src/: no include crosses into a layer above (docs/architecture.md).
add_test(NAME Layers.NoIncludeGoesUp
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers/layers_test.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(Layers.NoIncludeGoesUp PROPERTIES PASS_REGULAR_EXPRESSION "layers: PASS")

# `import floc` (tests/python, pytest): scenes, bit identity with floc run, arrays, frames equal
# to floc snapshot, movies, trajectories, Ctrl-C, the jobs. EGL. Needs Debian's python3-pytest.
if(TARGET floc_python)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE FLOC_NO_PYTEST OUTPUT_QUIET ERROR_QUIET)
  if(FLOC_NO_PYTEST EQUAL 0)
    add_test(NAME PythonGLTest.Module
             COMMAND sh -c "mkdir -p \"$1\" && exec \"$2\" -m pytest -q -p no:cacheprovider \
                            --basetemp=\"$1/python\" \"$3\"" pytest
                     ${CMAKE_BINARY_DIR}/test-scratch ${Python3_EXECUTABLE}
                     ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(PythonGLTest.Module PROPERTIES LABELS "gl;python" TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FLOC_EXE=$<TARGET_FILE:floc>")
    # The authors' published program against integrator.program = "fij-floc-2016" from the
    # same start (their code from a checkout named by FLOC_AUTHORS_SRC; skipped without).
    add_test(NAME AuthorsTest.PublishedProgramMatchesTheirs
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/authors/compare_authors.py)
    set_tests_properties(AuthorsTest.PublishedProgramMatchesTheirs PROPERTIES LABELS python
      SKIP_RETURN_CODE 77 ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
  else()
    message(STATUS "floc: no Python tests (install python3-pytest and python3-numpy)")
  endif()
endif()
