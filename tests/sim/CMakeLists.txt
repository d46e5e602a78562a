file(GLOB FLOC_SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_sim_tests SOURCES ${FLOC_SIM_TEST_SOURCES} LIBS floc_sim OpenMP::OpenMP_CXX)
