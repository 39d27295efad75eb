# Catch2 tests, laid out like the code they test. Every test case runs as its own ctest entry with the
# Khronos validation layer on; a validation error fails the test that caused it.
find_package(Catch2 3 REQUIRED)
include(Catch)

add_executable(defectmap_tests
  support/main.cpp
  support/gpu.cpp
  support/ci_dataset.cpp
  engine/device_choice_test.cpp
  engine/grid_test.cpp
  engine/context_test.cpp
  engine/buffer_test.cpp
  engine/dispatch_test.cpp
  kernels/area_integrate_test.cpp
  host/camera_test.cpp
  host/synth/defects_test.cpp
  host/synth/trajectory_test.cpp
  host/synth/render_test.cpp
  host/synth/dataset_test.cpp
  host/cluster/instances_test.cpp
  host/cluster/min_size_test.cpp
  host/cluster/area_fragments_test.cpp
  kernels/depth_warp_test.cpp
  host/scale/align_test.cpp
  kernels/project_vote_test.cpp
  host/vote/vote_test.cpp
  host/vote/few_views_test.cpp
  host/eval/mistakes_test.cpp
  host/eval/miss_views_test.cpp
  host/eval/width_split_test.cpp
  host/vote/region_classes_test.cpp
  host/run/defect_records_test.cpp
  host/vote/abutment_voting_test.cpp
  host/detect/masks_test.cpp
  host/detect/annotations_test.cpp
  host/detect/tiles_test.cpp
  host/detect/classical_test.cpp
  host/detect/tiles_cli_test.cpp
  host/io/colmap_model_test.cpp
  host/io/dataset_test.cpp
  host/io/image_file_test.cpp
  host/io/readers_fuzz_test.cpp
  host/quantify/crack_test.cpp
  host/quantify/crack_profile_test.cpp
  host/quantify/crack_width_test.cpp
  host/quantify/crack_strokes_test.cpp
  host/quantify/crack_trace_test.cpp
  host/quantify/bar_fit_test.cpp
  host/quantify/area_test.cpp
  host/quantify/area_pieces_test.cpp
  host/quantify/region_refine_test.cpp
  host/quantify/mask_margin_test.cpp
  host/run/pipeline_test.cpp
  host/run/resume_test.cpp
  host/run/frame_product_test.cpp
  host/run/config_test.cpp
  host/core/backend_test.cpp
  host/run/device_probe_test.cpp
  host/core/transfer_test.cpp
  host/vote/cull_test.cpp
  host/run/cli_errors_test.cpp
  host/cli/cli_conventions_test.cpp
  host/run/interrupt_test.cpp
  host/sfm/colmap_test.cpp
  host/sfm/colmap_diagnosis_test.cpp
  host/report/ifc_geometry_test.cpp
  host/report/surface_names_test.cpp
  host/report/las_test.cpp
  host/report/html_report_test.cpp)
target_include_directories(defectmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_link_libraries(defectmap_tests PRIVATE defectmap_host defectmap_engine defectmap_ref defectmap_spirv_headers defectmap_testdata Catch2::Catch2)
# Real test data lives beside the repository (../shared/data), never copied into it.
target_compile_definitions(defectmap_tests PRIVATE DEFECTMAP_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/test-cache"
  DEFECTMAP_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data" DEFECTMAP_BIN="$<TARGET_FILE:defectmap>")
add_dependencies(defectmap_tests defectmap)

catch_discover_tests(defectmap_tests
  DISCOVERY_MODE PRE_TEST
  PROPERTIES ENVIRONMENT "DEFECTMAP_VALIDATION=1")

# The benchmark verifies every kernel against its reference before timing and exits 1 on a mismatch: run it
# once, small, so a broken benchmark (or a kernel that drifts from its twin on its inputs) fails CI.
if(DEFECTMAP_BUILD_BENCH)
  add_test(NAME bench_smoke COMMAND defectmap-bench --reps 1 --cluster-points 20000 50000 --vote-points 20001 50000 --vote-views 7 65)
  set_tests_properties(bench_smoke PROPERTIES ENVIRONMENT "DEFECTMAP_VALIDATION=1" TIMEOUT 600)
endif()

# The README's first command ends in `defectmap demo`: run it once as a fixture, then check its outputs with
# real third-party readers: the JSON Schema (python3-jsonschema) and the IFC (web-ifc under Node), and score
# it with `defectmap eval`.
set(DEMO_DIR ${CMAKE_BINARY_DIR}/test-demo)
add_test(NAME demo_run COMMAND sh -c "DEFECTMAP_VALIDATION=1 \"$0\" -q demo --out \"$1\" > \"$1.stdout\""
  $<TARGET_FILE:defectmap> ${DEMO_DIR})
set_tests_properties(demo_run PROPERTIES FIXTURES_SETUP demo TIMEOUT 900)
add_test(NAME demo_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${DEMO_DIR})
set_tests_properties(demo_clean PROPERTIES FIXTURES_SETUP demo_clean)
set_tests_properties(demo_run PROPERTIES FIXTURES_REQUIRED demo_clean)
add_test(NAME demo_defects_schema COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/validate_defects.py
  ${CMAKE_SOURCE_DIR}/host/report/defects.schema.json ${DEMO_DIR}/run/defects.json)
add_test(NAME demo_ifc_parses COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/support/ifc_check/check.mjs
  ${DEMO_DIR}/run/defects.ifc ${DEMO_DIR}/run/defects.json)
add_test(NAME demo_las_reads COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/support/las_check/check.mjs
  ${DEMO_DIR}/run/points.las ${DEMO_DIR}/run/defects.json)
set_tests_properties(demo_las_reads PROPERTIES FIXTURES_REQUIRED demo)
add_test(NAME demo_eval COMMAND $<TARGET_FILE:defectmap> eval --gt ${DEMO_DIR}/scene/gt.json --pred ${DEMO_DIR}/run/defects.json)
set_tests_properties(demo_defects_schema demo_ifc_parses demo_eval PROPERTIES FIXTURES_REQUIRED demo)
set_tests_properties(demo_eval PROPERTIES PASS_REGULAR_EXPRESSION "detection: 13 ground truth")
# The report's 3D view, run headless in Node with the three.js it inlines (tests/support/report_check): decodes its
# points, draws, turns on a drag, and a click on a defect goes to its card.
if(EXISTS ${PROJECT_SOURCE_DIR}/host/report/viewer/node_modules/three/build/three.min.js)
  add_test(NAME demo_report_3d COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/support/report_check/viewer_check.mjs ${DEMO_DIR}/run/report.html)
  set_tests_properties(demo_report_3d PROPERTIES FIXTURES_REQUIRED demo PASS_REGULAR_EXPRESSION "viewer ok")
endif()
# The report in headless Chromium: no console error, the map's labels clear of one another (DOM boxes), the 3D
# view's WebGL canvas drawn (SwiftShader); its screenshot is left in the build folder (report-check/report.png).
find_program(CHROMIUM chromium)
if(CHROMIUM)
  add_test(NAME demo_report_browser COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/support/report_check/browser_check.sh
           ${DEMO_DIR}/run/report.html ${CMAKE_BINARY_DIR}/report-check)
  set_tests_properties(demo_report_browser PROPERTIES FIXTURES_REQUIRED demo PASS_REGULAR_EXPRESSION "report ok in chromium"
                       TIMEOUT 300)
endif()
# eval --json lists every false positive and every miss, each with a kind and a place; each matched crack's width
# error split into its deficit's and its contrast's, whose product is the whole.
add_test(NAME demo_eval_mistakes COMMAND sh -c "$0 eval --gt $1/scene/gt.json --pred $1/run/defects.json --json | /usr/bin/python3 -c \"
import json, sys
j = json.load(sys.stdin)
assert len(j['false_positives']) == j['predicted'] - j['true_positives'], j
assert len(j['misses']) == j['ground_truth'] - j['true_positives'], j
for e in j['false_positives'] + j['misses']:
    assert e['kind'] and len(e['centroid_mm']) == 3, e
for e in j['misses']:
    v = e['views']
    assert v['holding'] >= v['detected'] >= v['with_class'] >= 0, e
A = j['views_agree']
agreed_missed = sum(e['views']['with_class'] >= 2 and 2 * e['views']['with_class'] >= e['views']['holding'] for e in j['misses'])
assert 0 <= A['kept'] <= min(A['defects'], j['true_positives']) and A['defects'] - A['kept'] == agreed_missed, A
P = j['simulator_proxy']
assert 0 < P['recall_with_voting'] <= 1 and abs(P['recall_share'] - j['recall'] / P['recall_with_voting']) < 1e-9, P
for e in j['false_positives']:
    assert (e['kind'] == 'distractor') == ('distractor' in e), e
    if 'distractor' in e:
        d = e['distractor']
        assert d['kind'] in ('stain', 'joint', 'tie_hole') and d['frames_seen'] >= d['frames_masked'] >= 1 and 'gt' not in e, e
W = [m for m in j['matches'] if 'mean_width_mm' in m]
inside = sum(abs(m['mean_width_mm'][0] - m['mean_width_mm'][1]) <= m['mean_width_uncertainty_mm'] for m in W)
assert W and abs(j['crack_width_inside_interval'] - inside / len(W)) < 1e-9, j
assert j['matched_cracks_closed'] == sum(m['length_open_ends'] == 0 for m in j['matches'] if 'length_mm' in m), j
G = [g for m in j['matches'] for g in m.get('grades', [])]
assert G and sum(g['graded'] for g in j['grades'].values()) == len(G), j['grades']
assert sum(g['right'] for g in j['grades'].values()) == sum(g['right'] for g in G), j['grades']
assert all(g['right'] == (g['grade'] == g['truth_grade']) for g in G if not g['borderline']), G
S = [m for m in W if 'width_split' in m]
assert S and j['crack_width_split']['cracks'] == len(S), j['crack_width_split']
for m in S:
    s = m['width_split']
    assert abs(s['deficit_ratio'] * s['contrast_ratio'] - m['mean_width_mm'][0] / m['mean_width_mm'][1]) < 1e-9, m
    assert 0 < s['contrast_used'] <= 1 and 0 < s['contrast_truth'] <= 1 and s['contrast_source'], m
print('mistakes listed:', len(j['false_positives']), len(j['misses']))
\"" $<TARGET_FILE:defectmap> ${DEMO_DIR})
set_tests_properties(demo_eval_mistakes PROPERTIES FIXTURES_REQUIRED demo PASS_REGULAR_EXPRESSION "mistakes listed")
# Areas from the simulated detector's masks (dilated and jittered as a YOLO model's are, 1.5 px at its input):
# every matched class within 5 % mean (issue 16's target), each area with its boundary from the image in some view,
# and the truth inside the stated interval for most. Without refinement the demo's areas were 11-96 % too large.
add_test(NAME demo_areas COMMAND sh -c "$0 eval --gt $1/scene/gt.json --pred $1/run/defects.json --json | /usr/bin/python3 -c \"
import json, sys
j = json.load(sys.stdin)
d = {x['id']: x for x in json.load(open(sys.argv[1]))['defects']}
err = j['area_mean_abs_rel_error']
assert len(err) >= 4 and max(err.values()) <= 0.05, err
inside = n = 0
for m in j['matches']:
    if 'area_mm2' not in m: continue
    r = d[m['id']]
    assert any(v['region']['boundary'] == 'image' for v in r['views']), r['id']
    u = r['measurements']['area_mm2']['uncertainty']
    n += 1
    inside += abs(m['area_mm2'][0] - m['area_mm2'][1]) <= u
assert inside >= 0.8 * n, (inside, n)
print('areas within 5 %:', {k: round(v, 3) for k, v in err.items()}, inside, 'of', n, 'inside')
\" $1/run/defects.json" $<TARGET_FILE:defectmap> ${DEMO_DIR})
set_tests_properties(demo_areas PROPERTIES FIXTURES_REQUIRED demo PASS_REGULAR_EXPRESSION "areas within 5 %")
# The demo's printed next step runs as printed (the program's full path before `cmake --install`, "defectmap"
# once the installed one is on PATH).
add_test(NAME demo_next_step COMMAND sh -c "line=$(grep '^evaluate: ' \"$0.stdout\") && eval \"\${line#evaluate: }\""
  ${DEMO_DIR})
set_tests_properties(demo_next_step PROPERTIES FIXTURES_REQUIRED demo PASS_REGULAR_EXPRESSION "detection: 13 ground truth")

# The installed package: this build installed into a prefix, a downstream CMake project built against it
# alone (find_package(defectmap): defectmap::defectmap and defectmap::engine) and run, and the installed program.
set(INSTALL_DIR ${CMAKE_BINARY_DIR}/test-install)
set(DOWNSTREAM_DIR ${CMAKE_BINARY_DIR}/test-downstream)
add_test(NAME install_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${INSTALL_DIR} ${DOWNSTREAM_DIR})
add_test(NAME install_package COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${INSTALL_DIR})
add_test(NAME downstream_build COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${CMAKE_CURRENT_SOURCE_DIR}/install/downstream
  ${DOWNSTREAM_DIR} --build-generator ${CMAKE_GENERATOR} --build-options -DCMAKE_PREFIX_PATH=${INSTALL_DIR}
  --test-command kernels_only)
add_test(NAME downstream_run_pipeline COMMAND ${DOWNSTREAM_DIR}/run_pipeline ${DEMO_DIR}/scene/dataset.json ${DOWNSTREAM_DIR}/run)
add_test(NAME installed_program COMMAND ${INSTALL_DIR}/bin/defectmap selftest --device ref)
set_tests_properties(install_clean PROPERTIES FIXTURES_SETUP install_clean)
set_tests_properties(install_package PROPERTIES FIXTURES_SETUP installed FIXTURES_REQUIRED install_clean)
set_tests_properties(downstream_build PROPERTIES FIXTURES_SETUP downstream FIXTURES_REQUIRED installed TIMEOUT 600
  PASS_REGULAR_EXPRESSION "kernels_only: area 8.750 mm2 over 5 px")
set_tests_properties(downstream_run_pipeline PROPERTIES FIXTURES_REQUIRED "downstream;demo"
  PASS_REGULAR_EXPRESSION "downstream: [1-9][0-9]* defects")
set_tests_properties(installed_program PROPERTIES FIXTURES_REQUIRED installed)
# The installed Python package, with Debian's pytest (python3-pytest), against the demo's scene.
if(DEFECTMAP_BUILD_PYTHON)
  add_test(NAME python_module COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${INSTALL_DIR}/${DEFECTMAP_PYTHON_DIR}
    DEFECTMAP_TEST_PREFIX=${INSTALL_DIR} DEFECTMAP_DEMO_SCENE=${DEMO_DIR}/scene DEFECTMAP_TEST_WORK=${CMAKE_BINARY_DIR}/test-cache
    DEFECTMAP_VALIDATION=1 ${DEFECTMAP_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES FIXTURES_REQUIRED "installed;demo" TIMEOUT 600)
endif()

# Every real RGB-D sequence in shared/data, run with the classical detector: all measurements finite and
# physically possible, defects.json valid (skipped where shared/data is missing).
add_test(NAME real_sequences_classical COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/support/real_sequences.py
  $<TARGET_FILE:defectmap> ${CMAKE_SOURCE_DIR}/host/report/defects.schema.json ${CMAKE_SOURCE_DIR}/../shared/data)
set_tests_properties(real_sequences_classical PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
