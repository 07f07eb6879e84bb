# Shared test support (dataset paths, temp dirs, skip helpers).
add_library(fvg_testing INTERFACE)
target_include_directories(fvg_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(fvg_testing INTERFACE GTest::gtest)
target_compile_definitions(fvg_testing INTERFACE
  FVG_SHARED_DATASETS="${FVG_SHARED_DATASETS}"
  FVG_SOURCE_DATASETS="${FVG_SOURCE_DATASETS}"
  FVG_BIN_DIR="${CMAKE_BINARY_DIR}/bin")

# One folder per area: tests/<area>/CMakeLists.txt calling fvg_add_test(...).
foreach(area core io import sim silhouette recon hull eval hand grasp calib pipeline figures apps package workflows fuzz
             robustness)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()
if(FVG_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
