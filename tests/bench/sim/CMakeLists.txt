fvg_add_benchmark(NAME sim_bench SOURCES render_bench.cpp DEPS fvg_sim)
target_compile_definitions(sim_bench PRIVATE FVG_SHARED_DATASETS="${FVG_SHARED_DATASETS}")
