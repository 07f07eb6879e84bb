# App contract tests: --help, one-line errors naming the bad file, nothing left behind.
set(_bad_dir "/nonexistent/fvg-input")
set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check_app.sh)
macro(fvg_app_contract_test app bad)
  if(TARGET ${app})
    add_test(NAME app_contract.${app} COMMAND bash ${_check} $<TARGET_FILE:${app}> ${bad} ${ARGN})
  endif()
endmacro()
fvg_app_contract_test(fvg-render ${_bad_dir}/object.obj --object ${_bad_dir}/object.obj --out @OUT@)
fvg_app_contract_test(fvg-import ${_bad_dir} --format middlebury --input ${_bad_dir} --out @OUT@)
fvg_app_contract_test(fvg-silhouettes ${_bad_dir} --dataset ${_bad_dir} --out @OUT@)
fvg_app_contract_test(fvg-reconstruct ${_bad_dir} --dataset ${_bad_dir} --method sphere --out @OUT@)
fvg_app_contract_test(fvg-refine-poses ${_bad_dir} --dataset ${_bad_dir} --out @OUT@)
fvg_app_contract_test(fvg-plan ${_bad_dir}/surface.ply --surface ${_bad_dir}/surface.ply --out @OUT@)
fvg_app_contract_test(fvg-eval ${_bad_dir} --dataset ${_bad_dir} --methods sphere --out @OUT@)
fvg_app_contract_test(fvg-run ${_bad_dir} --dataset ${_bad_dir} --out @OUT@)

# One vocabulary (docs/cli.md): the flag table is up to date and the apps agree on every shared
# option; enumerations are checked; a run repeated from its config.toml is the same run.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND AND TARGET fvg-run AND TARGET fvg-eval)
  add_test(NAME cli.table
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/cli_table.py --bin $<TARGET_FILE_DIR:fvg-run>
                   --check ${PROJECT_SOURCE_DIR}/docs/cli.md)
endif()
if(TARGET fvg-render AND TARGET fvg-reconstruct)
  add_test(NAME cli.config COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_config.sh $<TARGET_FILE_DIR:fvg-render>)
endif()
