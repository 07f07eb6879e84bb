# The Snakemake workflow (workflows/) on its small config, run by pytest (workflows/tests): it
# calls the apps and, for perturb and report, the Python module.
if(NOT FVG_BUILD_PYTHON)
  message(FATAL_ERROR "the workflow test needs the Python module (-DFVG_BUILD_PYTHON=ON) or -DFVG_BUILD_TESTS=OFF")
endif()
find_program(FVG_SNAKEMAKE snakemake)
if(NOT FVG_SNAKEMAKE)
  message(FATAL_ERROR "the workflow test needs snakemake (Debian: snakemake; scripts/install-deps.sh installs it)")
endif()
add_test(NAME workflow.small
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/workflows/tests)
set(_workflow_env "FVG_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FVG_PYTHON_DIR=${FVG_PYTHON_DIR};FVG_SNAKEMAKE=${FVG_SNAKEMAKE}")
if(FVG_ASAN)  # the interpreters that load the module are not instrumented (scripts/asan.sh)
  list(APPEND _workflow_env ${FVG_SANITIZED_INTERPRETER_ENV})
endif()
set_tests_properties(workflow.small PROPERTIES TIMEOUT 600 ENVIRONMENT "${_workflow_env}")
