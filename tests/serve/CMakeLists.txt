file(GLOB FLOC_SERVE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_serve_tests SOURCES ${FLOC_SERVE_TEST_SOURCES}
                      LIBS floc_serve floc_app Boost::headers nlohmann_json::nlohmann_json
                           PkgConfig::FFMPEG)
