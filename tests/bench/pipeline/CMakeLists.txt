fvg_add_benchmark(NAME pipeline_bench SOURCES pipeline_bench.cpp DEPS fvg_pipeline)
