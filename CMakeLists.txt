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
find_package(HDF5 REQUIRED COMPONENTS CXX)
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

# One library: every room of src/granwave/ (one concept a file).
file(GLOB_RECURSE GRANWAVE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/granwave/*.cpp)
add_library(granwave_lib STATIC ${GRANWAVE_SOURCES})
target_include_directories(granwave_lib PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/generated)
target_include_directories(granwave_lib SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(granwave_lib PUBLIC Eigen3::Eigen tomlplusplus::tomlplusplus fmt::fmt
                      PkgConfig::FFTW3 ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_compile_definitions(granwave_lib PUBLIC ${HDF5_DEFINITIONS})
# Where `granwave paper` and `granwave sweep` find python/figures.py and sweep_figure.py
# (paper: overridable with --figures-script).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/granwave/study/paper.cpp
  ${PROJECT_SOURCE_DIR}/src/granwave/study/sweep.cpp PROPERTIES
  COMPILE_DEFINITIONS GRANWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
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

if(GRANWAVE_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(granwave_bench ${PROJECT_SOURCE_DIR}/bench/micro/engine_bench.cpp)
  target_link_libraries(granwave_bench PRIVATE granwave_lib benchmark::benchmark)
  add_executable(granwave_recording_cost ${PROJECT_SOURCE_DIR}/bench/recording_cost.cpp)
  target_link_libraries(granwave_recording_cost PRIVATE granwave_lib)
  target_compile_options(granwave_recording_cost PRIVATE -Wall -Wextra)
endif()

if(GRANWAVE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GRANWAVE_FUZZ)
  add_subdirectory(fuzz)
endif()
