# `stc weave --json` end to end: the JSON parses, the written mesh passes the independent checker
# (../shared/tools/hexcheck.py) against the input surface (box) or the modified surface that
# wedge resolution wrote with --surface-out (a plantri surface whose weave forms two wedges).
if(TARGET stc_cli AND EXISTS /usr/bin/python3 AND EXISTS ${PROJECT_SOURCE_DIR}/../shared/tools/hexcheck.py)
  add_test(NAME cli_weave_json_box
    COMMAND sh -c "mkdir -p cli-weave && \"$1\" weave \"$2\" -o cli-weave/box.exo --force --json > cli-weave/box.json && /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d[\"status\"]==\"STC_OK\" and d[\"hexes\"]==27 and d[\"resolution\"][\"wedges_driven\"]==0 and d[\"surface_changed\"] is False, d' cli-weave/box.json && /usr/bin/python3 \"$3\" cli-weave/box.exo \"$2\""
            cli_weave_json_box $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/examples/data/box_3x3x3.obj
            ${PROJECT_SOURCE_DIR}/../shared/tools/hexcheck.py)
  add_test(NAME cli_weave_json_wedges
    COMMAND sh -c "mkdir -p cli-weave && \"$1\" weave \"$2\" -o cli-weave/p.exo --force --json --surface-out cli-weave/p_surface.obj > cli-weave/p.json && /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); r=d[\"resolution\"]; assert d[\"status\"]==\"STC_OK\" and d[\"wedges_formed\"]>0 and r[\"wedges_driven\"]+r[\"wedges_collapsed\"]+r[\"wedges_met\"]==d[\"wedges_formed\"] and d[\"surface_changed\"] is True and d[\"checked_against\"]==\"modified surface\" and d[\"mesh_valid\"], d' cli-weave/p.json && /usr/bin/python3 \"$3\" cli-weave/p.exo cli-weave/p_surface.obj"
            cli_weave_json_wedges $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/../shared/surfaces/plantri/c3_F10_00001.obj
            ${PROJECT_SOURCE_DIR}/../shared/tools/hexcheck.py)
  # --preserve-surface on the same surface: refused (exit 1 or 2), naming the wedges, no file;
  # the JSON gives the stage that failed, the woven STC's figures, what the resolution had done
  # (both wedges driven, the surface changed: refused) and the wedges the message names.
  add_test(NAME cli_weave_preserve_surface
    COMMAND sh -c "mkdir -p cli-weave && rm -f cli-weave/keep.exo && if \"$1\" weave \"$2\" -o cli-weave/keep.exo --preserve-surface --json > cli-weave/keep.json 2> cli-weave/keep.err; then exit 1; fi; grep -q 'surface must be preserved' cli-weave/keep.err && grep -q 'hex ' cli-weave/keep.err && test ! -e cli-weave/keep.exo && /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); r=d[\"resolution\"]; assert d[\"status\"]==\"STC_ERROR_UNSUPPORTED\" and d[\"stage\"]==\"resolve\" and d[\"hexes\"]==3 and d[\"chords\"]==6 and d[\"wedges_formed\"]==2 and r[\"wedges_driven\"]==2 and r[\"surface_quads_opened\"]==2 and r[\"input_quads_removed\"]==4 and r[\"boundary_quads_added\"]==6 and r[\"knot_searched\"] and r[\"knot_search_trials\"]==2000 and r[\"wedges_left\"]==2 and all(\"hex %d (apex node %d)\" % (w[\"hex\"], w[\"apex\"]) in d[\"message\"] for w in r[\"wedges\"]) and len(r[\"wedges\"])==2, d' cli-weave/keep.json"
            cli_weave_preserve_surface $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/../shared/surfaces/plantri/c3_F10_00001.obj)
  # --resolve none: the weave's figures and the two wedges it left (1-based, as messages number
  # them), no file.
  add_test(NAME cli_weave_json_failure
    COMMAND sh -c "mkdir -p cli-weave && rm -f cli-weave/none.exo && if \"$1\" weave \"$2\" -o cli-weave/none.exo --resolve none --json > cli-weave/none.json 2> cli-weave/none.err; then exit 1; fi; test ! -e cli-weave/none.exo && /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); r=d[\"resolution\"]; assert d[\"status\"]==\"STC_ERROR_UNSUPPORTED\" and d[\"stage\"]==\"resolve\" and d[\"hexes\"]==3 and d[\"nodes\"]==12 and d[\"sheets\"]==2 and d[\"wedges_formed\"]==2 and d[\"steps\"]==6 and r[\"wedges_collapsed\"]+r[\"wedges_driven\"]+r[\"wedges_met\"]==0 and not r[\"knot_searched\"] and r[\"wedges\"]==[{\"hex\": 2, \"apex\": 10}, {\"hex\": 3, \"apex\": 2}], d' cli-weave/none.json"
            cli_weave_json_failure $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/../shared/surfaces/plantri/c3_F10_00001.obj)
  # --max-cpu-seconds far below the need (sphere_fine's weave takes seconds of CPU), with a
  # wall-clock limit far beyond it: LIMIT_EXCEEDED, exit 1, no file, the JSON naming the CPU
  # limit and the hexes made until then; a negative limit is a usage error.
  add_test(NAME cli_weave_cpu_limit
    COMMAND sh -c "mkdir -p cli-weave && rm -f cli-weave/cpu.exo && if \"$1\" weave \"$2\" -o cli-weave/cpu.exo --max-cpu-seconds 0.001 --max-seconds 1000 --json > cli-weave/cpu.json 2> cli-weave/cpu.err; then exit 1; fi; test ! -e cli-weave/cpu.exo && grep -q 'CPU time limit of 0.001 s reached after' cli-weave/cpu.err && /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d[\"status\"]==\"STC_ERROR_LIMIT_EXCEEDED\" and d[\"stage\"]==\"weave\" and d[\"message\"].startswith(\"CPU time limit of 0.001 s reached after %d hexes\" % d[\"hexes\"]), d' cli-weave/cpu.json && if \"$1\" weave \"$2\" -o cli-weave/cpu.exo --max-cpu-seconds -1 2> cli-weave/cpu.err; then exit 1; fi; grep -q 'max-cpu-seconds needs a number' cli-weave/cpu.err"
            cli_weave_cpu_limit $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/../shared/surfaces/gmsh/sphere_fine.obj)
  # Limits far beyond the need bound the smoothing, the validator, the writing and the final
  # check too (the mesh is written under a temporary name, checked, then renamed): the same
  # file byte for byte and the same JSON but for timings as without limits, --surface-out
  # written, no temporary file left beside the output.
  add_test(NAME cli_weave_limits_far
    COMMAND sh -c "rm -rf cli-lim && mkdir -p cli-lim && \"$1\" weave \"$2\" -o cli-lim/a.exo --json --surface-out cli-lim/a.obj > cli-lim/a.json && \"$1\" weave \"$2\" -o cli-lim/b.exo --json --surface-out cli-lim/b.obj --max-seconds 1000 --max-cpu-seconds 1000 > cli-lim/b.json && cmp cli-lim/a.exo cli-lim/b.exo && cmp cli-lim/a.obj cli-lim/b.obj && test \"$(ls cli-lim | tr '\\n' ' ')\" = 'a.exo a.json a.obj b.exo b.json b.obj ' && /usr/bin/python3 -c 'import json,sys\ndef strip(d):\n  return {k: strip(v) for k, v in d.items() if not k.endswith(\"seconds\") and k not in (\"output\", \"surface_out\")} if isinstance(d, dict) else d\na, b = (strip(json.load(open(f))) for f in sys.argv[1:3])\nassert a == b and a[\"status\"] == \"STC_OK\" and a[\"mesh_valid\"], (a, b)' cli-lim/a.json cli-lim/b.json"
            cli_weave_limits_far $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/../shared/surfaces/plantri/c3_F10_00001.obj)
  # OUT in a directory that does not exist: STC_ERROR_IO at the write stage, the message naming
  # OUT first (not only the temporary file it is written through), nothing created.
  add_test(NAME cli_weave_out_missing_dir
    COMMAND sh -c "rm -rf cli-nodir && if \"$1\" weave \"$2\" -o cli-nodir/sub/x.exo --json > cli-nodir.json 2> cli-nodir.err; then exit 1; fi; test ! -e cli-nodir && grep -q '^stc weave: STC_ERROR_IO: cli-nodir/sub/x.exo: cannot be written' cli-nodir.err && /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d[\"status\"]==\"STC_ERROR_IO\" and d[\"stage\"]==\"write\" and d[\"message\"].startswith(\"cli-nodir/sub/x.exo: cannot be written\"), d' cli-nodir.json"
            cli_weave_out_missing_dir $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/examples/data/box_3x3x3.obj)
  # The validator's refusals in the JSON's resolution object: c3_F14_00008's one-at-a-time
  # resolution ends in a state the strict check refuses (one invalid finish); a knot search
  # path is kept.
  add_test(NAME cli_weave_json_invalid_finish
    COMMAND sh -c "mkdir -p cli-weave && \"$1\" weave \"$2\" -o cli-weave/f8.exo --force --json --no-smooth > cli-weave/f8.json && /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); r=d[\"resolution\"]; assert d[\"status\"]==\"STC_OK\" and r[\"invalid_finishes\"]==1 and r[\"invalid_steps_undone\"]==0 and r[\"knot_searched\"], d' cli-weave/f8.json"
            cli_weave_json_invalid_finish $<TARGET_FILE:stc_cli> ${PROJECT_SOURCE_DIR}/../shared/surfaces/plantri/c3_F14_00008.obj)
endif()
# The fuzz targets' committed corpora (seeds and crash regressions, fuzz/corpus/*) replayed by a
# plain main() in the ordinary suite: under ASan/UBSan in CI's sanitizer build.
foreach(t obj off exodus hex_api weave)
  string(REGEX REPLACE "_api$" "" corpus ${t})
  add_executable(fuzz_replay_${t} ${PROJECT_SOURCE_DIR}/fuzz/fuzz_${t}.cpp
                 ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp)
  target_include_directories(fuzz_replay_${t} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_replay_${t} PRIVATE stc)
  add_test(NAME fuzz_replay_${t} COMMAND fuzz_replay_${t} ${PROJECT_SOURCE_DIR}/fuzz/corpus/${corpus})
endforeach()
