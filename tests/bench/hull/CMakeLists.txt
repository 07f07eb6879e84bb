fvg_add_benchmark(NAME hull_bench SOURCES exact_hull_bench.cpp DEPS fvg_hull fvg_recon fvg_io fvg_eval)
