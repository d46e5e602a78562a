file(GLOB FLOC_EXPERIMENT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_experiment_tests SOURCES ${FLOC_EXPERIMENT_TEST_SOURCES}
                      LIBS floc_experiment nlohmann_json::nlohmann_json PkgConfig::FFMPEG)
# The MPI path: mpirun of the floc this tree built (when it was built with MPI).
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(floc_experiment_tests PRIVATE FLOC_TEST_MPIRUN="${MPIEXEC_EXECUTABLE}")
endif()
