file(GLOB FLOC_IO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
floc_add_test_program(floc_io_tests SOURCES ${FLOC_IO_TEST_SOURCES} LIBS floc_io)
# The H5MD tests edit files with HDF5 itself, to make what floc's writer never writes.
target_include_directories(floc_io_tests PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(floc_io_tests PRIVATE ${HDF5_C_LIBRARIES})
