# libFuzzer targets (configure with clang++ and -DGRANWAVE_FUZZ=ON; scripts/fuzz.sh does it all).
# The library is compiled with -fsanitize=fuzzer-no-link (top-level CMakeLists.txt) plus the
# sanitizers of GRANWAVE_SANITIZE; each target links libFuzzer's main with -fsanitize=fuzzer.
#   fuzz_config   granwave::parse_config on arbitrary text     corpus: fuzz/corpus/config
#   fuzz_packing  granwave::load_packing on arbitrary files    corpus: fuzz/corpus/packing
#   fuzz_packing_fields  load_packing on valid HDF5 files with fuzz-chosen attributes/datasets
#                        (types, shapes, values)               corpus: fuzz/corpus/packing_fields
#   fuzz_hdf5_structure  load_packing, read_case_data and describe_file on valid packing and results
#                        files whose HDF5 structure is changed (datatypes, dataspaces, attributes,
#                        objects added or removed, checksum kept/dropped/recomputed)
#                                                              corpus: fuzz/corpus/hdf5_structure
foreach(name fuzz_config fuzz_packing fuzz_packing_fields fuzz_hdf5_structure)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE granwave_lib)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
