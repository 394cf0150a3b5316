cmake_minimum_required(VERSION 3.20)
project(granwave VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRANWAVE_OPENMP "Build with OpenMP threading" ON)
option(GRANWAVE_MPI "Build with MPI (slab decomposition, distributed ensembles; OpenMPI from Debian)" ON)
option(GRANWAVE_NATIVE "Optimise for the CPU of the build machine (-march=native)" ON)
option(GRANWAVE_TESTS "Build the test suite" ON)
option(GRANWAVE_BENCH "Build the micro-benchmarks (Google Benchmark)" ON)
option(GRANWAVE_PYTHON "Build the Python module `granwave` (Debian's pybind11-dev, python3-dev)" ON)
# Sanitizers for every target, compile and link (scripts/sanitize.sh): e.g. address,undefined.
set(GRANWAVE_SANITIZE "" CACHE STRING "Sanitizers for every target (-fsanitize=LIST), e.g. address,undefined")
# libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh); adds coverage instrumentation.
option(GRANWAVE_FUZZ "Build the libFuzzer targets of fuzz/ (needs clang)" OFF)
if(GRANWAVE_SANITIZE)
  add_compile_options(-fsanitize=${GRANWAVE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${GRANWAVE_SANITIZE})
endif()
if(GRANWAVE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRANWAVE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# HL: the dimension scales of results.h5 (H5DSset_scale, H5DSattach_scale; Debian's libhdf5-dev ships it)
find_package(HDF5 REQUIRED COMPONENTS CXX HL)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
if(GRANWAVE_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
if(GRANWAVE_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
if(GRANWAVE_PYTHON)
  # Debian's python3 (numpy, h5py): not another interpreter on the PATH (pyenv, conda).
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(FATAL_ERROR "GRANWAVE_PYTHON: the Python module needs python3-dev and pybind11-dev "
                        "(scripts/install-deps.sh installs them); or configure with -DGRANWAVE_PYTHON=OFF")
  endif()
endif()
include(GNUInstallDirs)

# One library: every room of src/granwave/ (one concept a file).
file(GLOB_RECURSE GRANWAVE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/granwave/*.cpp)
add_library(granwave_lib STATIC ${GRANWAVE_SOURCES})
add_library(granwave::granwave ALIAS granwave_lib)
# Installed as libgranwave.a, exported as granwave::granwave (find_package(granwave)).
set_target_properties(granwave_lib PROPERTIES OUTPUT_NAME granwave EXPORT_NAME granwave)
target_include_directories(granwave_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                           $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
if(GRANWAVE_PYTHON)
  # linked into the Python module (a shared object); no semantic interposition, so that the
  # engine's calls inline as in the executable (bench/: the same ns per particle-step).
  set_target_properties(granwave_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(granwave_lib PRIVATE -fno-semantic-interposition)
endif()
target_include_directories(granwave_lib SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(granwave_lib PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus fmt::fmt
                      PkgConfig::FFTW3 ${HDF5_CXX_LIBRARIES} ${HDF5_HL_LIBRARIES} ${HDF5_LIBRARIES})
target_compile_definitions(granwave_lib PUBLIC ${HDF5_DEFINITIONS})
# Where `granwave paper` and `granwave sweep` find python/figures.py and sweep_figure.py
# (study/figure_scripts.hpp; paper: overridable with --figures-script): installed beside the
# binary, else in this source tree.
set(GRANWAVE_SCRIPTS_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/granwave/python)
file(RELATIVE_PATH GRANWAVE_INSTALLED_SCRIPTS /${CMAKE_INSTALL_BINDIR} /${GRANWAVE_SCRIPTS_INSTALL_DIR})
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/granwave/study/figure_scripts.cpp PROPERTIES
  COMPILE_DEFINITIONS "GRANWAVE_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";GRANWAVE_INSTALLED_SCRIPTS=\"${GRANWAVE_INSTALLED_SCRIPTS}\"")
target_compile_options(granwave_lib PRIVATE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
# sqrt need not set errno (we never read it): lets the force loops vectorise.
target_compile_options(granwave_lib PRIVATE -fno-math-errno)
if(GRANWAVE_NATIVE)
  target_compile_options(granwave_lib PUBLIC -march=native)
endif()
if(GRANWAVE_MPI)
  # the C API only (MPI::MPI_CXX carries OpenMPI's include path and libmpi)
  target_link_libraries(granwave_lib PUBLIC MPI::MPI_CXX)
  target_compile_definitions(granwave_lib PUBLIC GRANWAVE_HAVE_MPI=1)
endif()
if(GRANWAVE_OPENMP)
  target_link_libraries(granwave_lib PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(granwave_lib PUBLIC GRANWAVE_HAVE_OPENMP=1)
endif()

configure_file(${PROJECT_SOURCE_DIR}/src/granwave/core/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/granwave/core/version.hpp @ONLY)

add_executable(granwave ${PROJECT_SOURCE_DIR}/apps/granwave/main.cpp)
target_link_libraries(granwave PRIVATE granwave_lib CLI11::CLI11)
target_compile_options(granwave PRIVATE -Wall -Wextra)

# The Python module: build/python/granwave/ is the package (import with PYTHONPATH=build/python).
if(GRANWAVE_PYTHON)
  pybind11_add_module(_granwave ${PROJECT_SOURCE_DIR}/apps/python/granwave_module.cpp)
  target_link_libraries(_granwave PRIVATE granwave_lib)
  target_compile_options(_granwave PRIVATE -Wall -Wextra)
  set_target_properties(_granwave PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/granwave)
  file(GLOB GRANWAVE_PY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/granwave/*.py)
  set(GRANWAVE_PY_BUILT "")
  foreach(source ${GRANWAVE_PY_SOURCES})
    get_filename_component(name ${source} NAME)
    add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/python/granwave/${name}
                       COMMAND ${CMAKE_COMMAND} -E copy ${source} ${PROJECT_BINARY_DIR}/python/granwave/${name}
                       DEPENDS ${source})
    list(APPEND GRANWAVE_PY_BUILT ${PROJECT_BINARY_DIR}/python/granwave/${name})
  endforeach()
  add_custom_target(granwave_python ALL DEPENDS ${GRANWAVE_PY_BUILT})
  add_dependencies(_granwave granwave_python)
  # Debian's layout: /usr -> lib/python3/dist-packages; any other prefix ->
  # lib/python3.X/dist-packages (where Debian's python3 looks under /usr/local).
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(GRANWAVE_PYTHON_INSTALL_DIR_DEFAULT lib/python3/dist-packages)
  else()
    set(GRANWAVE_PYTHON_INSTALL_DIR_DEFAULT lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
  endif()
  set(GRANWAVE_PYTHON_INSTALL_DIR ${GRANWAVE_PYTHON_INSTALL_DIR_DEFAULT} CACHE STRING
      "where `cmake --install` puts the granwave package, relative to the prefix")
endif()

# cmake --install build --prefix P: the binary, libgranwave.a and its headers, the CMake package
# (find_package(granwave) -> granwave::granwave), the Python package and the figure scripts.
install(TARGETS granwave RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS granwave_lib EXPORT granwaveTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/granwave DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/granwave/core/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/granwave/core)
install(FILES python/figures.py python/granwave_h5.py python/sweep_figure.py python/packing_figure.py python/pressure_figure.py
        DESTINATION ${GRANWAVE_SCRIPTS_INSTALL_DIR})
install(EXPORT granwaveTargets NAMESPACE granwave:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granwave)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/granwaveConfig.cmake.in
  ${PROJECT_BINARY_DIR}/granwaveConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granwave)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granwaveConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granwaveConfig.cmake ${PROJECT_BINARY_DIR}/granwaveConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granwave)
if(GRANWAVE_PYTHON)
  install(TARGETS _granwave LIBRARY DESTINATION ${GRANWAVE_PYTHON_INSTALL_DIR}/granwave)
  install(FILES ${GRANWAVE_PY_SOURCES} DESTINATION ${GRANWAVE_PYTHON_INSTALL_DIR}/granwave)
endif()

if(GRANWAVE_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(granwave_bench ${PROJECT_SOURCE_DIR}/bench/micro/engine_bench.cpp)
  target_link_libraries(granwave_bench PRIVATE granwave_lib benchmark::benchmark)
  add_executable(granwave_recording_cost ${PROJECT_SOURCE_DIR}/bench/recording_cost.cpp)
  target_link_libraries(granwave_recording_cost PRIVATE granwave_lib)
  target_compile_options(granwave_recording_cost PRIVATE -Wall -Wextra)
  # results.h5's write time (deflate levels, derived datasets) against the stepping time
  add_executable(granwave_hdf5_write_cost ${PROJECT_SOURCE_DIR}/bench/hdf5_write_cost.cpp)
  target_link_libraries(granwave_hdf5_write_cost PRIVATE granwave_lib)
  target_compile_options(granwave_hdf5_write_cost PRIVATE -Wall -Wextra)
endif()

if(GRANWAVE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GRANWAVE_FUZZ)
  add_subdirectory(fuzz)
endif()
