file(GLOB FLOC_PLOT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_plot_tests SOURCES ${FLOC_PLOT_TEST_SOURCES} LIBS floc_plot)
target_include_directories(floc_plot_tests PRIVATE ${STB_INCLUDE_DIR})
