# libFuzzer targets (configure with CC=clang CXX=clang++ -DSTC_FUZZ=ON): the OBJ/OFF parsers,
# the Exodus reader, the C API on arbitrary hex and quad soups, and the weaver (stc_weave
# bounded by max_seconds and max_hexes) on small quad soups.
foreach(name fuzz_obj fuzz_off fuzz_exodus fuzz_hex_api fuzz_weave)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE stc)
endforeach()
