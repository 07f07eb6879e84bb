fvg_add_benchmark(NAME pipeline_bench SOURCES pipeline_bench.cpp DEPS fvg_pipeline)
if(TARGET pipeline_bench)
  target_compile_definitions(pipeline_bench PRIVATE FVG_SHARED_DATASETS_DIR="${FVG_SHARED_DATASETS}")
endif()
