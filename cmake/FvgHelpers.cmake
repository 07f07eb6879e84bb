include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Every listed source must exist: a typo or a file left out of a commit is a configure error, not
# a library that silently lacks a translation unit. Absolute paths may name generated files.
function(_fvg_check_sources)
  foreach(src IN LISTS ARGN)
    if(NOT IS_ABSOLUTE "${src}" AND NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${src}")
      message(FATAL_ERROR "${CMAKE_CURRENT_SOURCE_DIR}/${src}: source file listed but missing")
    endif()
  endforeach()
endfunction()

# HEAVY_SOURCES of a target are compiled as their own translation units, outside the unity
# batches (FVG_UNITY_BUILD): the CGAL, PCL and Ceres units and others of ~25 s or more, whose
# batch would otherwise be recompiled whole after any edit and lengthen the build's critical path.
function(_fvg_heavy_sources)
  _fvg_check_sources(${ARGN})
  if(ARGN)
    set_source_files_properties(${ARGN} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
endfunction()

# fvg_add_library(NAME fvg_<x> SOURCES ... [HEAVY_SOURCES ...] DEPS ... [PRIVATE_DEPS ...])
# Library folders follow libs/<x>/{include/fvg/<x>,src}; public headers are included as <fvg/<x>/...>.
# The library is also fvg::<x> (the name consumers of the installed package use) and is installed
# with its headers as component <x> of the CMake package (see fvg_install_package).
# Without sources it is a header-only (INTERFACE) library.
function(fvg_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;HEAVY_SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_NAME MATCHES "^fvg_([a-z0-9_]+)$")
    message(FATAL_ERROR "fvg_add_library: NAME must be fvg_<component>, got '${ARG_NAME}'")
  endif()
  set(component ${CMAKE_MATCH_1})
  _fvg_check_sources(${ARG_SOURCES})
  _fvg_heavy_sources(${ARG_HEAVY_SOURCES})
  list(APPEND ARG_SOURCES ${ARG_HEAVY_SOURCES})
  set(include_dirs $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(NOT ARG_SOURCES)
    add_library(${ARG_NAME} INTERFACE)
    target_include_directories(${ARG_NAME} INTERFACE ${include_dirs})
    target_link_libraries(${ARG_NAME} INTERFACE ${ARG_DEPS})
  else()
    add_library(${ARG_NAME} STATIC ${ARG_SOURCES})
    target_include_directories(${ARG_NAME} PUBLIC ${include_dirs})
    target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  endif()
  set_target_properties(${ARG_NAME} PROPERTIES EXPORT_NAME ${component})
  add_library(fvg::${component} ALIAS ${ARG_NAME})
  set_property(GLOBAL APPEND PROPERTY FVG_PACKAGE_COMPONENTS ${component})
  install(TARGETS ${ARG_NAME} EXPORT fvg-${component}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/include")
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
  endif()
endfunction()

# fvg_add_app(NAME fvg-<stage> SOURCES ... DEPS ...)
function(fvg_add_app)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  _fvg_check_sources(${ARG_SOURCES})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE fvg_app ${ARG_DEPS})
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  install(TARGETS ${ARG_NAME} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# fvg_add_test(NAME <test_exe> SOURCES ... [HEAVY_SOURCES ...] DEPS ...) — GoogleTest, registered
# with CTest. Tests get FVG_SHARED_DATASETS / FVG_SOURCE_DATASETS / FVG_BIN_DIR as compile definitions.
function(fvg_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;HEAVY_SOURCES;DEPS" ${ARGN})
  _fvg_check_sources(${ARG_SOURCES})
  _fvg_heavy_sources(${ARG_HEAVY_SOURCES})
  list(APPEND ARG_SOURCES ${ARG_HEAVY_SOURCES})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} fvg_testing GTest::gtest_main)
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# fvg_add_benchmark(NAME <bench_exe> SOURCES ... DEPS ...)
function(fvg_add_benchmark)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  if(NOT FVG_BUILD_BENCHMARKS)
    return()
  endif()
  _fvg_check_sources(${ARG_SOURCES})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  set_target_properties(${ARG_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

# How a consumer of the installed package finds one link dependency of an fvg library: appends
# find_dependency() lines to `lines_var` (or nothing when the dependency needs no package, e.g. an
# absolute library path). Static libraries carry their private dependencies as $<LINK_ONLY:...>,
# so those are needed at link time too (their headers and compile flags stay private).
function(_fvg_dependency_lines dep lines_var opencv_var pcl_var)
  set(lines ${${lines_var}})
  set(opencv ${${opencv_var}})
  set(pcl ${${pcl_var}})
  if(dep MATCHES "^opencv_(.+)$")
    list(APPEND opencv ${CMAKE_MATCH_1})
  elseif(dep MATCHES "^pcl_(.+)$")
    list(APPEND pcl ${CMAKE_MATCH_1})
  elseif(dep MATCHES "^(VTK|FLANN)::")
    # Part of ${PCL_LIBRARIES}: PCL's own config finds them.
  elseif(dep STREQUAL "Eigen3::Eigen")
    list(APPEND lines "find_dependency(Eigen3 3.4 NO_MODULE)")
  elseif(dep STREQUAL "nlohmann_json::nlohmann_json")
    list(APPEND lines "find_dependency(nlohmann_json 3.11)")
  elseif(dep STREQUAL "Threads::Threads")
    list(APPEND lines "find_dependency(Threads)")
  elseif(dep STREQUAL "CLI11::CLI11")
    list(APPEND lines "find_dependency(CLI11 2)")
  elseif(dep STREQUAL "CGAL::CGAL")
    list(APPEND lines "set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)\nfind_dependency(CGAL 5.5)")
  elseif(dep STREQUAL "TBB::tbb")
    list(APPEND lines "find_dependency(TBB)")
  elseif(dep STREQUAL "Ceres::ceres")
    list(APPEND lines "find_dependency(Ceres 2.1)")
  elseif(dep STREQUAL "Boost::headers" OR dep STREQUAL "Boost::boost")
    list(APPEND lines "find_dependency(Boost 1.74)")
  elseif(dep MATCHES "^Boost::(.+)$")
    list(APPEND opencv "boost:${CMAKE_MATCH_1}")  # gathered into one find_dependency(Boost COMPONENTS ...)
  elseif(dep STREQUAL "PkgConfig::LIBZIP")
    string(JOIN "\n" block
           "find_dependency(PkgConfig)"
           "if(NOT TARGET PkgConfig::LIBZIP)"
           "  pkg_check_modules(LIBZIP QUIET IMPORTED_TARGET libzip)"
           "  if(NOT TARGET PkgConfig::LIBZIP)"
           "    set(fvg_NOT_FOUND_MESSAGE \"fvg: libzip not found through pkg-config (Debian: libzip-dev)\")"
           "    set(fvg_FOUND FALSE)"
           "    return()"
           "  endif()"
           "endif()")
    list(APPEND lines "${block}")
  elseif(IS_ABSOLUTE "${dep}")
    # A library file (e.g. libqhull_r.so found with find_library): linked by path.
  else()
    message(FATAL_ERROR "cmake/FvgHelpers.cmake: no rule for how consumers of the installed fvg package "
                        "find the link dependency '${dep}'; add one to _fvg_dependency_lines")
  endif()
  set(${lines_var} ${lines} PARENT_SCOPE)
  set(${opencv_var} ${opencv} PARENT_SCOPE)
  set(${pcl_var} ${pcl} PARENT_SCOPE)
endfunction()

# Installs the CMake package: per library (component) its exported targets fvg::<x> and the
# find_dependency() calls its link interface needs; fvgConfig.cmake loads only the requested
# components (find_package(fvg COMPONENTS recon) needs neither PCL nor Ceres) and their
# dependencies, in dependency order; fvgConfigVersion.cmake. Call once, after every library exists.
function(fvg_install_package)
  get_property(components GLOBAL PROPERTY FVG_PACKAGE_COMPONENTS)
  set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/fvg)
  set(generated ${CMAKE_BINARY_DIR}/package)
  set(deps_table "")
  foreach(component IN LISTS components)
    get_target_property(links fvg_${component} INTERFACE_LINK_LIBRARIES)
    if(NOT links)
      set(links "")
    endif()
    set(internal "")
    set(lines "")
    set(opencv "")
    set(pcl "")
    foreach(dep IN LISTS links)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.+)>$" "\\1" dep "${dep}")
      if(dep MATCHES "^fvg_(.+)$")
        list(APPEND internal ${CMAKE_MATCH_1})
      else()
        _fvg_dependency_lines("${dep}" lines opencv pcl)
      endif()
    endforeach()
    set(boost ${opencv})
    list(FILTER boost INCLUDE REGEX "^boost:")
    list(FILTER opencv EXCLUDE REGEX "^boost:")
    list(TRANSFORM boost REPLACE "^boost:" "")
    if(boost)
      list(REMOVE_DUPLICATES boost)
      string(JOIN " " boost_components ${boost})
      list(APPEND lines "find_dependency(Boost 1.74 COMPONENTS ${boost_components})")
    endif()
    if(opencv)
      list(REMOVE_DUPLICATES opencv)
      string(JOIN " " opencv_components ${opencv})
      list(APPEND lines "find_dependency(OpenCV 4 COMPONENTS ${opencv_components})")
    endif()
    if(pcl)
      list(REMOVE_DUPLICATES pcl)
      string(JOIN " " pcl_components ${pcl})
      # PCL's config finds VTK, whose MPI part needs the C language.
      string(JOIN "\n" block
           "if(NOT CMAKE_C_COMPILER_LOADED)"
           "  set(fvg_NOT_FOUND_MESSAGE \"fvg::${component} links PCL, whose CMake config needs the C language: project(<name> C CXX)\")"
           "  set(fvg_FOUND FALSE)"
           "  return()"
           "endif()"
           "find_dependency(PCL 1.13 COMPONENTS ${pcl_components})")
      list(APPEND lines "${block}")
    endif()
    list(REMOVE_DUPLICATES lines)
    list(REMOVE_DUPLICATES internal)
    list(JOIN lines "\n" body)
    file(CONFIGURE OUTPUT ${generated}/fvg-${component}-dependencies.cmake
         CONTENT "# Packages that fvg::${component} needs (generated by cmake/FvgHelpers.cmake).\n${body}\n")
    string(APPEND deps_table "set(_fvg_internal_${component} ${internal})\n")
    set(_internal_${component} ${internal})
    install(EXPORT fvg-${component}-targets NAMESPACE fvg:: FILE fvg-${component}-targets.cmake
            DESTINATION ${config_dir})
    install(FILES ${generated}/fvg-${component}-dependencies.cmake DESTINATION ${config_dir})
  endforeach()

  # Dependency order (a component's targets file checks that the targets it references exist).
  set(ordered "")
  set(remaining ${components})
  while(remaining)
    set(progress FALSE)
    foreach(component IN LISTS remaining)
      set(ready TRUE)
      foreach(dep IN LISTS _internal_${component})
        if(NOT dep IN_LIST ordered)
          set(ready FALSE)
        endif()
      endforeach()
      if(ready)
        list(APPEND ordered ${component})
        list(REMOVE_ITEM remaining ${component})
        set(progress TRUE)
      endif()
    endforeach()
    if(NOT progress)
      message(FATAL_ERROR "fvg libraries depend on each other in a cycle: ${remaining}")
    endif()
  endwhile()

  set(FVG_PACKAGE_COMPONENTS ${ordered})
  set(FVG_PACKAGE_DEPENDENCY_TABLE "${deps_table}")
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fvgConfig.cmake.in ${generated}/fvgConfig.cmake
                                INSTALL_DESTINATION ${config_dir}
                                PATH_VARS CMAKE_INSTALL_DATADIR CMAKE_INSTALL_BINDIR)
  # 0.x: minor versions may change the API.
  write_basic_package_version_file(${generated}/fvgConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${generated}/fvgConfig.cmake ${generated}/fvgConfigVersion.cmake DESTINATION ${config_dir})
endfunction()
