# Google Benchmark programs, one folder per area: tests/bench/<area>/CMakeLists.txt.
foreach(area core io import sim silhouette recon hull eval hand grasp calib pipeline figures)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()
