file(GLOB FLOC_PIPELINE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_pipeline_tests SOURCES ${FLOC_PIPELINE_TEST_SOURCES}
                      LIBS floc_pipeline)
