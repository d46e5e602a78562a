file(GLOB FLOC_RECORD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(FLOC_RECORD_TEST_SOURCES)
  floc_add_test_program(floc_record_tests SOURCES ${FLOC_RECORD_TEST_SOURCES}
                        LIBS floc_record PkgConfig::FFMPEG PkgConfig::TURBOJPEG)
endif()
