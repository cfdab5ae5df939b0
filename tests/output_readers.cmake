# Output readers: `stc weave` writes the bundled 3 x 3 x 3 box, then independent readers open
# the file: meshio (python3-meshio), netCDF4 (python3-netcdf4, as plain netCDF) and ParaView's
# Exodus reader (pvpython from Debian's paraview, under xvfb-run). scripts/setup.sh installs all
# of them; a reader that is truly absent makes its test skip (exit 77) with a message saying
# which package is missing. The scripts are in tests/readers/ and run with Debian's
# /usr/bin/python3 (not a python from PATH).
if(TARGET stc_cli)
  set(STC_READERS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/readers)
  set(STC_READERS_OUT ${CMAKE_CURRENT_BINARY_DIR}/readers-out)
  set(STC_READERS_BOX ${PROJECT_SOURCE_DIR}/examples/data/box_3x3x3.obj)
  # The box has 3 x 3 x 3 unit cells: its hex mesh has 27 cubes.
  set(STC_READERS_BOX_HEXES 27)
  # Runs a reader script with /usr/bin/python3, or skips when that python is absent.
  set(STC_READERS_PY [=[if [ ! -x /usr/bin/python3 ]; then echo "SKIP: /usr/bin/python3 is absent (Debian package python3)"; exit 77; fi; exec /usr/bin/python3 "$@"]=])

  add_test(NAME readers_weave_box
    COMMAND sh -c "rm -rf \"$3\" && mkdir -p \"$3\" && \"$1\" weave \"$2\" -o \"$3/box_3x3x3.exo\" --json > \"$3/weave.json\""
            readers_weave_box $<TARGET_FILE:stc_cli> ${STC_READERS_BOX} ${STC_READERS_OUT})
  set_tests_properties(readers_weave_box PROPERTIES FIXTURES_SETUP stc_readers_box)

  add_test(NAME readers_meshio
    COMMAND sh -c "${STC_READERS_PY}" readers_meshio
            ${STC_READERS_DIR}/check_meshio.py ${STC_READERS_OUT}/box_3x3x3.exo ${STC_READERS_BOX_HEXES})
  add_test(NAME readers_netcdf4
    COMMAND sh -c "${STC_READERS_PY}" readers_netcdf4
            ${STC_READERS_DIR}/check_netcdf4.py ${STC_READERS_OUT}/box_3x3x3.exo ${STC_READERS_BOX}
            ${STC_READERS_OUT}/weave.json)
  add_test(NAME readers_paraview
    COMMAND sh -c [=[
      if ! command -v pvpython >/dev/null 2>&1; then echo "SKIP: pvpython is absent (Debian package paraview)"; exit 77; fi
      if ! command -v xvfb-run >/dev/null 2>&1; then echo "SKIP: xvfb-run is absent (Debian package xvfb)"; exit 77; fi
      if ! command -v xauth >/dev/null 2>&1; then echo "SKIP: xauth, which xvfb-run needs, is absent (Debian package xauth)"; exit 77; fi
      exec xvfb-run -a pvpython "$@"]=] readers_paraview
            ${STC_READERS_DIR}/check_paraview.py ${STC_READERS_OUT}/box_3x3x3.exo ${STC_READERS_BOX_HEXES})
  set_tests_properties(readers_meshio readers_netcdf4 readers_paraview PROPERTIES
    FIXTURES_REQUIRED stc_readers_box SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
