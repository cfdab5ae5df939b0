# Every shared plantri surface through `stc weave`, checked by ../shared/tools/hexcheck.py as well
# as by `stc check` (they must agree). Release only: the weave searches are slow unoptimised.
if(TARGET stc_cli AND CMAKE_BUILD_TYPE STREQUAL "Release" AND EXISTS /usr/bin/python3
   AND EXISTS ${PROJECT_SOURCE_DIR}/../shared/tools/hexcheck.py)
  add_test(NAME weave_hexcheck_plantri
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/weave_hexcheck.sh $<TARGET_FILE:stc_cli>
            ${PROJECT_SOURCE_DIR}/../shared ${CMAKE_CURRENT_BINARY_DIR}/weave-hexcheck)
  set_tests_properties(weave_hexcheck_plantri PROPERTIES TIMEOUT 1200)
endif()
