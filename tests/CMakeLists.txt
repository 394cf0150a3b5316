find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per file tests/test_<room>.cpp; each test case is its own ctest entry.
file(GLOB GRANWAVE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${GRANWAVE_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  # temp_cleanup.cpp: a passing program removes the temporaries it made (/tmp/granwave-...-PID)
  add_executable(${name} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/temp_cleanup.cpp)
  target_link_libraries(${name} PRIVATE granwave_lib GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    GRANWAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRANWAVE_BINARY="$<TARGET_FILE:granwave>")
  add_dependencies(${name} granwave)
  # ctest runs tests side by side on all cores: one OpenMP thread each (tests of threading set
  # their own counts), and no spinning threads that would steal a core from another test.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endforeach()

# MPI: the slab decomposition engine test on 2 and 3 ranks (one process is covered above), and
# granwave run / paper under mpirun (test_mpi.cpp launches mpirun itself). --oversubscribe: more
# ranks than cores; run-as-root allowed for CI containers; LeakSanitizer off for the ranks in
# sanitizer builds (OpenMPI keeps memory until exit, see scripts/sanitize.sh).
if(GRANWAVE_MPI)
  find_program(GRANWAVE_MPIRUN NAMES mpirun mpiexec REQUIRED)
  foreach(ranks 2 3)
    add_test(NAME mpi.SlabDomain.${ranks}ranks
      COMMAND ${GRANWAVE_MPIRUN} --oversubscribe -np ${ranks} $<TARGET_FILE:test_slab_domain>)
    set_tests_properties(mpi.SlabDomain.${ranks}ranks PROPERTIES TIMEOUT 600 PROCESSORS ${ranks}
      ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endforeach()
  target_compile_definitions(test_mpi PRIVATE GRANWAVE_MPIRUN="${GRANWAVE_MPIRUN}")
endif()

# The figure pipeline end to end: granwave run + granwave analyse on two tiny cases, then
# python/figures.py (Debian's python3 with numpy, h5py and matplotlib; scripts/install-deps.sh).
find_program(GRANWAVE_FIGURES_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GRANWAVE_FIGURES_PYTHON)
  add_test(NAME python.figures
    COMMAND ${GRANWAVE_FIGURES_PYTHON} ${PROJECT_SOURCE_DIR}/python/test_figures.py $<TARGET_FILE_DIR:granwave>)
  set_tests_properties(python.figures PROPERTIES TIMEOUT 300
    ENVIRONMENT "OMP_NUM_THREADS=1;MPLBACKEND=Agg")
  # The packing figure: granwave relax on two tiny packings, then python/packing_figure.py.
  add_test(NAME python.packing_figure
    COMMAND ${GRANWAVE_FIGURES_PYTHON} ${PROJECT_SOURCE_DIR}/python/test_packing_figure.py $<TARGET_FILE_DIR:granwave>)
  set_tests_properties(python.packing_figure PROPERTIES TIMEOUT 300
    ENVIRONMENT "OMP_NUM_THREADS=1;MPLBACKEND=Agg")
else()
  message(STATUS "tests: no /usr/bin/python3, python.figures not registered")
endif()

# The Python module against the CLI (python/tests, Debian's python3-pytest), and the install
# into a temporary prefix: find_package(granwave) in a consumer, the module imported from there.
if(GRANWAVE_PYTHON)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, h5py, numpy" RESULT_VARIABLE GRANWAVE_NO_PYTEST
                  OUTPUT_QUIET ERROR_QUIET)
  if(GRANWAVE_NO_PYTEST)
    message(FATAL_ERROR "tests: the Python module's tests need python3-pytest, python3-h5py and python3-numpy "
                        "(scripts/install-deps.sh); or configure with -DGRANWAVE_PYTHON=OFF")
  endif()
  add_test(NAME python.module
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python.module PROPERTIES TIMEOUT 600
    ENVIRONMENT "OMP_NUM_THREADS=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRANWAVE_BINARY=$<TARGET_FILE:granwave>")
  add_test(NAME install.FindPackageConsumerAndPythonModuleWorkFromAPrefix
    COMMAND ${PROJECT_SOURCE_DIR}/tests/install/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(install.FindPackageConsumerAndPythonModuleWorkFromAPrefix PROPERTIES TIMEOUT 600
    ENVIRONMENT "OMP_NUM_THREADS=1")
endif()

