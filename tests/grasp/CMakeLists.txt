fvg_add_test(NAME grasp_test
  SOURCES quality_test.cpp normals_test.cpp planner_test.cpp collision_test.cpp trajectory_test.cpp
          ground_truth_test.cpp plan_app_test.cpp
  DEPS fvg_grasp fvg_hand fvg_recon fvg_io)
