# libFuzzer targets (the fuzz preset; scripts/fuzz runs them): the scene loader, and each
# trajectory reader.
add_executable(fuzz_scene fuzz_scene.cpp)
target_link_libraries(fuzz_scene PRIVATE floc_scene)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
foreach(format h5md xyz lammps)
  add_executable(fuzz_${format} fuzz_trajectory.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE FLOC_FUZZ_FORMAT="${format}")
  target_link_libraries(fuzz_${format} PRIVATE floc_io)
  target_link_options(fuzz_${format} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_h5md PRIVATE FLOC_FUZZ_H5MD=1)
target_include_directories(fuzz_h5md PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(fuzz_h5md PRIVATE ${HDF5_C_LIBRARIES})
