fvg_add_library(NAME fvg_app
  SOURCES src/app.cpp src/version.cpp
  DEPS fvg_core CLI11::CLI11)

# The git commit is read at every build (not only at configure time); the header is rewritten only
# when it changes, so only version.cpp recompiles and only what links fvg_app relinks.
find_package(Git QUIET)
set(_fvg_version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/fvg_git_version.h)
add_custom_target(fvg_git_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${_fvg_version_header}
          -DVERSION=${PROJECT_VERSION} -DGIT_EXECUTABLE=${GIT_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/cmake/FvgGitVersion.cmake
  BYPRODUCTS ${_fvg_version_header}
  VERBATIM)
add_dependencies(fvg_app fvg_git_version)
target_include_directories(fvg_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Outside the unity file, so that a new commit recompiles version.cpp alone.
set_source_files_properties(src/version.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
