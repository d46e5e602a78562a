file(GLOB FLOC_EXPERIMENT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_experiment_tests SOURCES ${FLOC_EXPERIMENT_TEST_SOURCES}
                      LIBS floc_experiment nlohmann_json::nlohmann_json PkgConfig::FFMPEG)
