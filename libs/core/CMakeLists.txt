fvg_add_library(NAME fvg_core
  SOURCES src/camera.cpp src/rigid3.cpp src/fs.cpp src/json.cpp src/limits.cpp src/output_folder.cpp src/progress.cpp
          src/provenance.cpp src/memory.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads TBB::tbb)
