# doctest suite: one executable per test file, discovered by ctest.
find_package(doctest REQUIRED)
file(GLOB STC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_library(stc_test_main STATIC doctest_main.cpp)
target_link_libraries(stc_test_main PUBLIC doctest::doctest)
foreach(src ${STC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${EXODUS_INCLUDE_DIR})
  target_compile_definitions(${name} PRIVATE
    STC_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    STC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STC_BINARY_DIR="${CMAKE_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE stc stc_test_main)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# ---- packaging, the C99 ABI and the README example (build/release; keep this block last) -------
# Each public header compiles on its own as strict C99 (and as C++, through its extern "C"
# guards); the check is a compiler run per header, so a new header is picked up by the glob.
# clang, when installed, checks too: its -pedantic and -Wextra differ from gcc's in places.
file(GLOB STC_C99_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/host_api/include/stc/*.h)
find_program(STC_CLANG NAMES clang clang-14)
foreach(header ${STC_C99_HEADERS})
  get_filename_component(STC_C99_HEADER ${header} NAME)
  get_filename_component(header_name ${header} NAME_WE)
  set(header_tu ${CMAKE_CURRENT_BINARY_DIR}/c99/header_${header_name}.c)
  configure_file(c99/header_only.c.in ${header_tu} @ONLY)
  add_test(NAME c99_header_${header_name}
    COMMAND ${CMAKE_C_COMPILER} -std=c99 -pedantic -Wall -Wextra -Wstrict-prototypes -Werror -fsyntax-only
            -I${PROJECT_SOURCE_DIR}/host_api/include ${header_tu})
  if(STC_CLANG)
    add_test(NAME c99_header_clang_${header_name}
      COMMAND ${STC_CLANG} -std=c99 -pedantic -Wall -Wextra -Wstrict-prototypes -Werror -fsyntax-only
              -I${PROJECT_SOURCE_DIR}/host_api/include ${header_tu})
  endif()
  add_test(NAME cxx_header_${header_name}
    COMMAND ${CMAKE_CXX_COMPILER} -x c++ -std=c++11 -pedantic -Wall -Wextra -Werror -fsyntax-only
            -I${PROJECT_SOURCE_DIR}/host_api/include ${header_tu})
endforeach()
# A strict C99 program using the API (versions, every status name, struct_size); part of the
# build, so a header that stops being C99 breaks the build at once.
add_executable(c99_api ${CMAKE_CURRENT_SOURCE_DIR}/c99/c99_api.c)
set_target_properties(c99_api PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c99_api PRIVATE -pedantic -Wall -Wextra -Wstrict-prototypes -Werror)
target_link_libraries(c99_api PRIVATE stc)
add_test(NAME c99_api COMMAND c99_api)
# Install into ${CMAKE_BINARY_DIR}/consumer-prefix, then build and run tests/consumer against
# it with find_package(stc) and with pkg-config.
add_test(NAME consumer_package
  COMMAND ${CMAKE_COMMAND} -E env CC=${CMAKE_C_COMPILER} CMAKE=${CMAKE_COMMAND}
          bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR})
set_tests_properties(consumer_package PROPERTIES TIMEOUT 600)
# The last step of the README's first command, on the bundled example: weave the box surface,
# then check the written mesh against it.
if(TARGET stc_cli)
  add_test(NAME readme_example
    COMMAND sh -c "mkdir -p readme-out && rm -f readme-out/box_3x3x3.exo && \"$1\" weave \"$2\" -o readme-out/box_3x3x3.exo --force && \"$1\" check readme-out/box_3x3x3.exo --surface \"$2\""
            readme_example $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/examples/data/box_3x3x3.obj)
endif()
# stc coarsen / stc refine on the shared sphere mesh: the results must pass `stc check`
# (combinatorial validity) — the figures are in the wedge tests.
if(TARGET stc_cli AND EXISTS ${PROJECT_SOURCE_DIR}/../shared/meshes/hexvol_sphere.exo)
  add_test(NAME cli_coarsen_refine
    COMMAND sh -c "mkdir -p cli-out && \"$1\" coarsen \"$2\" --face 65:5 -o cli-out/coarse.exo --force && \"$1\" check cli-out/coarse.exo && \"$1\" refine \"$2\" --edges 768,3,769 -o cli-out/fine.exo --force && \"$1\" check cli-out/fine.exo"
            cli_coarsen_refine $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/../shared/meshes/hexvol_sphere.exo)
endif()
# Output readers (meshio, netCDF4, ParaView) and weave reliability (limits, determinism):
# each in its own file so that they can grow independently.
include(${CMAKE_CURRENT_SOURCE_DIR}/output_readers.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/weave_reliability.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/weave_surfaces.cmake OPTIONAL)
