# The installed CMake package: installs the build into a temporary prefix, then configures, builds
# and runs a consumer project that uses find_package(fvg) (consumer/), and checks the installed
# apps and Python module.
add_test(NAME package.install_and_consume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/work ${PROJECT_VERSION}
                 ${Python3_EXECUTABLE})
set_tests_properties(package.install_and_consume PROPERTIES TIMEOUT 600)
if(FVG_ASAN)
  # The installed libraries are instrumented: the consumer is built and linked with the same
  # sanitizers, and the installed Python module is loaded with their runtimes preloaded.
  set_tests_properties(package.install_and_consume PROPERTIES ENVIRONMENT
    "FVG_CONSUMER_SANITIZE=-fsanitize=address,undefined;FVG_PYTHON_PRELOAD=${FVG_SANITIZER_PRELOAD}")
endif()

# A listed source file that does not exist is a configure error naming it.
add_test(NAME package.missing_source_is_an_error
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/expect_configure_error.sh ${CMAKE_CURRENT_SOURCE_DIR}/missing_source
                 ${CMAKE_CURRENT_BINARY_DIR}/missing_source ${PROJECT_SOURCE_DIR}
                 "missing_source/not_written_yet.cpp: source file listed but missing")
