# One folder per app: apps/<stage>/CMakeLists.txt calling fvg_add_app(NAME fvg-<stage> ...).
foreach(app render import silhouettes reconstruct eval plan run refine-poses)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${app}/CMakeLists.txt")
    add_subdirectory(${app})
  endif()
endforeach()
