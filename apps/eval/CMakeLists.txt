fvg_add_app(NAME fvg-eval SOURCES main.cpp DEPS fvg_eval)
