# The bad-input corpus (docs/robustness.md): bad_input.sh runs each case against the real apps.
set(_script ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh)
set(_base ${CMAKE_BINARY_DIR}/robustness-base)
set(_data ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(_cases
  silhouettes_out_is_input_fails_late import_into_existing_dataset_fails render_interrupted_keeps_old
  view_name_escapes image_path_escapes
  focal_1e18 tolerance_1e300 hand_12_fingers replay_steps_100000 ns_1e8 eval_samples_4e9
  ply_header_claims_2e8_vertices fifo_and_device_inputs
  render_threads_100000 points_beyond_float_range ground_truth_mesh_1e300
  colmap_images_without_points2d plan_degenerate_surface sphere_radius_negative
  errors_name_the_file bad_option_values_exit_2 run_late_failure_and_stale_report run_silhouettes_folder_moves
  unicode_paths)
foreach(app fvg-render fvg-import fvg-silhouettes fvg-reconstruct fvg-plan fvg-eval fvg-run)
  if(NOT TARGET ${app})
    return()
  endif()
endforeach()
add_test(NAME robustness.setup COMMAND bash ${_script} ${CMAKE_BINARY_DIR}/bin ${_base} ${_data} setup)
set_tests_properties(robustness.setup PROPERTIES FIXTURES_SETUP robustness_base TIMEOUT 300)
foreach(case IN LISTS _cases)
  add_test(NAME robustness.${case} COMMAND bash ${_script} ${CMAKE_BINARY_DIR}/bin ${_base} ${_data} ${case})
  set_tests_properties(robustness.${case} PROPERTIES FIXTURES_REQUIRED robustness_base TIMEOUT 600)
endforeach()
