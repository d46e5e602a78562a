file(GLOB FLOC_RENDER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(FLOC_RENDER_TEST_SOURCES)
  floc_add_test_program(floc_render_tests SOURCES ${FLOC_RENDER_TEST_SOURCES}
                        LIBS floc_render floc_record)
endif()
