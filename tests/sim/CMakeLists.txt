file(GLOB FLOC_SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_sim_tests SOURCES ${FLOC_SIM_TEST_SOURCES} LIBS floc_sim OpenMP::OpenMP_CXX)

# The whole program once more per SIMD target (FLOC_SIMD): every kernel test on every target
# this CPU runs; one it cannot run is reported as skipped.
foreach(target scalar avx2 avx512)
  add_test(NAME SimTestsOn.${target} COMMAND floc_sim_tests)
  set_tests_properties(SimTestsOn.${target} PROPERTIES ENVIRONMENT FLOC_SIMD=${target}
                       SKIP_RETURN_CODE 77 LABELS floc_sim_tests)
endforeach()
