fvg_add_app(NAME fvg-plan SOURCES main.cpp DEPS fvg_grasp fvg_hand fvg_recon fvg_io fvg_eval)
