cmake_minimum_required(VERSION 3.25)
project(floc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLOC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLOC_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FLOC_WERROR "Treat warnings as errors" OFF)
option(FLOC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLOC_TSAN "Build with ThreadSanitizer" OFF)
option(FLOC_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz)" OFF)
option(FLOC_PYTHON "Build the Python module (import floc): needs pybind11-dev, python3-dev" ON)
# The baseline every floc binary needs. The hot loops also come compiled for AVX2 and
# AVX-512 and are picked at run time (src/sim/simd.h), so the default runs on any x86-64 CPU
# since 2009 at full speed; FLOC_ARCH=native builds for this CPU only. Results do not depend
# on it (FP contraction is off).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(FLOC_X86 ON)
  set(FLOC_ARCH_DEFAULT "x86-64-v2")
else()
  set(FLOC_X86 OFF)
  set(FLOC_ARCH_DEFAULT "")
endif()
set(FLOC_ARCH "${FLOC_ARCH_DEFAULT}" CACHE STRING
    "Value for -march: the CPUs the binary runs on (empty: the compiler's default)")

# The libraries also go into the Python module (a shared object): position-independent code.
# The floc executable links them as before (calls within it are bound at link time).
if(FLOC_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(glm REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GL REQUIRED IMPORTED_TARGET gl)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast (header-only): floc serve's HTTP and WebSocket
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

# Git revision for run.json.
execute_process(COMMAND git describe --always --dirty --abbrev=12
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE FLOC_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT FLOC_GIT_REVISION)
  set(FLOC_GIT_REVISION "unknown")
endif()

# Flags shared by every floc target.
add_library(floc_flags INTERFACE)
target_compile_options(floc_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow
  # No fused multiply-add contraction: results are bit-identical whatever -march says.
  -ffp-contract=off
  # sqrt never sees a negative here; without errno it compiles to one instruction.
  -fno-math-errno
  # Nothing reads the floating-point exception flags: GCC may then vectorise selects over
  # divisions and loads without AVX-512 masks (clang's default). No value changes.
  -fno-trapping-math)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # Clang reports each `omp simd` loop it leaves scalar (the max reductions); the results are
  # the same bits either way. Its -Wconversion also implies -Wsign-conversion, which GCC's
  # does not in C++: the same warnings on both compilers.
  target_compile_options(floc_flags INTERFACE -Wno-pass-failed -Wno-sign-conversion)
endif()
if(FLOC_ARCH)
  target_compile_options(floc_flags INTERFACE -march=${FLOC_ARCH})
endif()
if(FLOC_WERROR)
  target_compile_options(floc_flags INTERFACE -Werror)
endif()
if(FLOC_SANITIZE OR FLOC_FUZZ)
  target_compile_options(floc_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                              -fno-sanitize-recover=undefined)
  target_link_options(floc_flags INTERFACE -fsanitize=address,undefined)
endif()
if(FLOC_TSAN)
  target_compile_options(floc_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(floc_flags INTERFACE -fsanitize=thread)
  # target_clones resolvers run before ThreadSanitizer is initialised and crash there.
  target_compile_definitions(floc_flags INTERFACE FLOC_NO_TARGET_CLONES)
endif()
# Every library (and test) instrumented for libFuzzer's coverage as well (clang), with ASan and
# UBSan: the fuzz targets link libFuzzer (-fsanitize=fuzzer, tests/fuzz), everything else links
# only the sanitizers' runtime, which has the coverage hooks. One build (preset clang) is then
# the clang suite, the ASan + UBSan suite and the fuzz targets.
if(FLOC_FUZZ)
  target_compile_options(floc_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()

# --- floc_sim: the model. No GL, no files, no threads of its own (OpenMP loops only).
# The kernels of each SIMD target are compiled with that target's flags; simd.cpp picks.
file(GLOB FLOC_SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
if(FLOC_X86)
  set_source_files_properties(src/sim/kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(src/sim/kernels_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "-mavx2;-mavx512f;-mavx512vl")
else()
  list(FILTER FLOC_SIM_SOURCES EXCLUDE REGEX ".*/kernels_avx(2|512)\\.cpp$")
endif()
add_library(floc_sim STATIC ${FLOC_SIM_SOURCES})
target_include_directories(floc_sim PUBLIC src)
target_link_libraries(floc_sim PUBLIC floc_flags PRIVATE OpenMP::OpenMP_CXX)
if(FLOC_X86)
  target_compile_definitions(floc_sim PRIVATE FLOC_HAVE_X86_KERNELS)
endif()

# --- floc_scene: TOML scenes -> validated settings.
file(GLOB FLOC_SCENE_SOURCES CONFIGURE_DEPENDS src/scene/*.cpp)
add_library(floc_scene STATIC ${FLOC_SCENE_SOURCES})
target_link_libraries(floc_scene PUBLIC floc_sim floc_render_settings tomlplusplus::tomlplusplus
                      PRIVATE nlohmann_json::nlohmann_json)

# --- floc_plot: axis ticks (shared by the in-frame overlay and the figures) and the
# experiments' figures, drawn with Cairo (PNG, SVG, PDF) in the overlay's font (FreeType).
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-ft cairo-svg cairo-pdf freetype2)
file(GLOB FLOC_PLOT_SOURCES CONFIGURE_DEPENDS src/plot/*.cpp)
add_library(floc_plot STATIC ${FLOC_PLOT_SOURCES})
target_include_directories(floc_plot PUBLIC src)
target_link_libraries(floc_plot PUBLIC floc_flags PRIVATE PkgConfig::CAIRO)

# --- floc_render: EGL + OpenGL 3.3 core, trails, cube, overlay. Knows no simulation.
add_library(floc_render_settings INTERFACE)
target_include_directories(floc_render_settings INTERFACE src)
file(GLOB FLOC_RENDER_SOURCES CONFIGURE_DEPENDS src/render/*.cpp)
add_library(floc_render STATIC ${FLOC_RENDER_SOURCES})
target_include_directories(floc_render PUBLIC src PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(floc_render PUBLIC floc_flags floc_render_settings floc_plot glm::glm
                      PRIVATE PkgConfig::EGL PkgConfig::GL)
target_compile_definitions(floc_render PUBLIC
  FLOC_SHADER_DIR="${CMAKE_SOURCE_DIR}/shaders" FLOC_ASSET_DIR="${CMAKE_SOURCE_DIR}/assets")

# --- floc_record: PNG and MP4 writers. Takes RGBA pixels; knows no GL.
file(GLOB FLOC_RECORD_SOURCES CONFIGURE_DEPENDS src/record/*.cpp)
add_library(floc_record STATIC ${FLOC_RECORD_SOURCES})
target_include_directories(floc_record PUBLIC src PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(floc_record PUBLIC floc_flags PRIVATE PkgConfig::FFMPEG ZLIB::ZLIB PkgConfig::TURBOJPEG)

# --- floc_io: trajectory files (H5MD on HDF5, extended XYZ, LAMMPS dumps).
file(GLOB FLOC_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
add_library(floc_io STATIC ${FLOC_IO_SOURCES})
target_include_directories(floc_io PUBLIC src PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(floc_io PUBLIC floc_sim floc_flags PRIVATE ${HDF5_C_LIBRARIES})


# --- floc_analysis: observables beyond E (order tensor, gyration tensor, g(r), bond order),
# with Eigen; reads states, never changes them.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
file(GLOB FLOC_ANALYSIS_SOURCES CONFIGURE_DEPENDS src/analysis/*.cpp)
add_library(floc_analysis STATIC ${FLOC_ANALYSIS_SOURCES})
target_link_libraries(floc_analysis PUBLIC floc_sim floc_flags PRIVATE Eigen3::Eigen)

# --- floc_pipeline: sources of states (a live Simulation, a trajectory file), the sinks that
# observe them (logs, trajectory writers, the frame maker, the recorder), the job that runs one
# into the others, run.json and progress. Below every command: app/ and serve/ use it, it knows
# neither.
file(GLOB FLOC_PIPELINE_SOURCES CONFIGURE_DEPENDS src/pipeline/*.cpp)
add_library(floc_pipeline STATIC ${FLOC_PIPELINE_SOURCES})
target_link_libraries(floc_pipeline PUBLIC floc_scene floc_sim floc_io floc_render floc_record
                      floc_analysis Threads::Threads OpenMP::OpenMP_CXX
                      PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(floc_pipeline PRIVATE FLOC_VERSION="${PROJECT_VERSION}"
                           FLOC_GIT_REVISION="${FLOC_GIT_REVISION}")

# --- floc_serve: the live session (simulation + renderer on a thread), its HTTP/JSON API
# and the Beast server. The API knows no sockets (tests and the fuzz target call it).
file(GLOB FLOC_SERVE_SOURCES CONFIGURE_DEPENDS src/serve/*.cpp)
add_library(floc_serve STATIC ${FLOC_SERVE_SOURCES})
target_link_libraries(floc_serve PUBLIC floc_pipeline floc_scene floc_sim floc_render floc_record
                      Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json Boost::headers PkgConfig::TURBOJPEG)

# --- floc_experiment: the paper's experiments: ensemble statistics, the encounter, the
# figures.
file(GLOB FLOC_EXPERIMENT_SOURCES CONFIGURE_DEPENDS src/experiment/*.cpp)
add_library(floc_experiment STATIC ${FLOC_EXPERIMENT_SOURCES})
target_link_libraries(floc_experiment PUBLIC floc_sim floc_plot floc_flags)

# --- MPI (optional): `mpirun -np P floc experiment ...` spreads an experiment's runs over the
# ranks. Found when Open MPI's development files are there (libopenmpi-dev); FLOC_MPI=OFF
# builds without.
option(FLOC_MPI "build with MPI when it is found" ON)
if(FLOC_MPI)
  find_package(MPI COMPONENTS C QUIET)
endif()

# --- the floc command: the command line and each command's configuration (app/).
file(GLOB FLOC_APP_SOURCES CONFIGURE_DEPENDS src/app/*.cpp)
list(FILTER FLOC_APP_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(floc_app STATIC ${FLOC_APP_SOURCES})
target_link_libraries(floc_app PRIVATE nlohmann_json::nlohmann_json)
if(MPI_C_FOUND)
  target_link_libraries(floc_app PRIVATE MPI::MPI_C)
  # The C API only (Open MPI's mpi.h would pull in its deprecated C++ bindings).
  set_source_files_properties(src/app/cluster.cpp PROPERTIES COMPILE_DEFINITIONS
                              "FLOC_HAVE_MPI;OMPI_SKIP_MPICXX=1;MPICH_SKIP_MPICXX=1")
  message(STATUS "floc: with MPI (${MPI_C_LIBRARY_VERSION_STRING})")
endif()
target_link_libraries(floc_app PUBLIC floc_pipeline floc_scene floc_sim floc_io floc_render floc_record floc_serve floc_experiment floc_analysis CLI11::CLI11
                      Threads::Threads OpenMP::OpenMP_CXX)
target_compile_definitions(floc_app PRIVATE FLOC_SCENE_DIR="${CMAKE_SOURCE_DIR}/scenes")
add_executable(floc src/app/main.cpp)
target_link_libraries(floc PRIVATE floc_app)

# --- the Python module: build/<preset>/python/floc (PYTHONPATH=that folder), installed into
# Debian's Python path (lib/python3.X/dist-packages under /usr/local or, in the .deb, /usr).
if(FLOC_PYTHON)
  # Debian's python3, for which python3-numpy is installed (not another one on the PATH).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    set(FLOC_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/floc)
    set(FLOC_PYTHON_INSTALL_DIR
        "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
        "Where `cmake --install` puts the floc package, under the prefix")
    pybind11_add_module(floc_python MODULE src/python/module.cpp src/python/live_simulation.cpp)
    set_target_properties(floc_python PROPERTIES OUTPUT_NAME _core
                          LIBRARY_OUTPUT_DIRECTORY ${FLOC_PYTHON_DIR})
    target_link_libraries(floc_python PRIVATE floc_app floc_flags)
    target_compile_definitions(floc_python PRIVATE FLOC_VERSION="${PROJECT_VERSION}"
                               FLOC_BUILT_EXE="$<TARGET_FILE:floc>"
                               FLOC_SCENE_DIR="${CMAKE_SOURCE_DIR}/scenes")
    file(GLOB FLOC_PYTHON_FILES CONFIGURE_DEPENDS python/floc/*)
    add_custom_command(
      OUTPUT ${FLOC_PYTHON_DIR}/.copied
      COMMAND ${CMAKE_COMMAND} -E copy ${FLOC_PYTHON_FILES} ${FLOC_PYTHON_DIR}
      COMMAND ${CMAKE_COMMAND} -E touch ${FLOC_PYTHON_DIR}/.copied
      DEPENDS ${FLOC_PYTHON_FILES} VERBATIM)
    add_custom_target(floc_python_files ALL DEPENDS ${FLOC_PYTHON_DIR}/.copied)
    add_dependencies(floc_python floc_python_files)
    # The keys as a Literal type for editors (_keys.pyi), made from the built module.
    if(NOT CMAKE_CROSSCOMPILING AND NOT FLOC_SANITIZE AND NOT FLOC_TSAN)
      add_custom_command(
        OUTPUT ${FLOC_PYTHON_DIR}/_keys.pyi
        COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/python/tools/make_keys_stub.py
                ${FLOC_PYTHON_DIR}/_keys.pyi
        DEPENDS floc_python floc_python_files ${CMAKE_SOURCE_DIR}/python/tools/make_keys_stub.py
        VERBATIM)
      add_custom_target(floc_python_stub ALL DEPENDS ${FLOC_PYTHON_DIR}/_keys.pyi)
      install(FILES ${FLOC_PYTHON_DIR}/_keys.pyi DESTINATION ${FLOC_PYTHON_INSTALL_DIR}/floc)
    endif()
    install(TARGETS floc_python LIBRARY DESTINATION ${FLOC_PYTHON_INSTALL_DIR}/floc)
    install(FILES ${FLOC_PYTHON_FILES} DESTINATION ${FLOC_PYTHON_INSTALL_DIR}/floc)
    message(STATUS "floc: the Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")
  else()
    message(STATUS "floc: no Python module (install pybind11-dev and python3-dev)")
  endif()
endif()

if(FLOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLOC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FLOC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# --- install: the command, and what it reads at run time, under the prefix (an installed
# floc finds share/floc/ next to its bin/: src/render/data_dir.h).
include(GNUInstallDirs)
install(TARGETS floc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY shaders assets scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/floc)
# The README with what it links to (docs/, the demo picture), so its links resolve installed.
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY assets/demo DESTINATION ${CMAKE_INSTALL_DOCDIR}/assets)
# Bash completion and the man page, made from the built floc's own command line (and its
# scene keys), so they never fall behind it. The man page needs Debian's help2man
# (scripts/setup.sh installs it); without it there is none.
if(NOT CMAKE_CROSSCOMPILING)
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/floc.bash
    COMMAND sh -c "\"$<TARGET_FILE:floc>\" completion bash > \"${CMAKE_BINARY_DIR}/floc.bash\""
    DEPENDS floc VERBATIM)
  set(FLOC_GENERATED_DOCS ${CMAKE_BINARY_DIR}/floc.bash)
  install(FILES ${CMAKE_BINARY_DIR}/floc.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
          RENAME floc)
  find_program(FLOC_HELP2MAN help2man)
  if(FLOC_HELP2MAN)
    add_custom_command(
      OUTPUT ${CMAKE_BINARY_DIR}/floc.1
      COMMAND ${FLOC_HELP2MAN} --no-info --section=1
              "--name=simulate and record the Farkas-Wang 3D flocking model headlessly"
              --output=${CMAKE_BINARY_DIR}/floc.1 $<TARGET_FILE:floc>
      DEPENDS floc VERBATIM)
    list(APPEND FLOC_GENERATED_DOCS ${CMAKE_BINARY_DIR}/floc.1)
    install(FILES ${CMAKE_BINARY_DIR}/floc.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  endif()
  add_custom_target(floc_generated_docs ALL DEPENDS ${FLOC_GENERATED_DOCS})
endif()

# cpack -G DEB: a Debian package whose Depends are found from the binary's libraries.
set(CPACK_PACKAGE_NAME floc)
set(CPACK_PACKAGE_VENDOR "floc")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Farkas-Wang 3D flocking model: simulate and record movies headlessly (EGL)")
set(CPACK_PACKAGE_CONTACT "floc developers <floc@localhost>")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Loaded at run time, not linked: Mesa's EGL and its software GL (llvmpipe) for machines
# without a GPU driver.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libegl-mesa0, libgl1-mesa-dri")
# `import floc` (in Debian's Python path) wants NumPy; the command does not.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-numpy")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGE_INSTALL_DIRECTORY floc)
include(CPack)
