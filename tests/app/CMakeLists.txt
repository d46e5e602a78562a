file(GLOB FLOC_APP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_app_tests SOURCES ${FLOC_APP_TEST_SOURCES}
                      LIBS floc_app PkgConfig::FFMPEG)
add_dependencies(floc_app_tests floc)
