fvg_add_benchmark(NAME grasp_bench SOURCES grasp_bench.cpp DEPS fvg_grasp fvg_hand)
