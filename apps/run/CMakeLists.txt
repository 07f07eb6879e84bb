fvg_add_app(NAME fvg-run SOURCES main.cpp DEPS fvg_pipeline fvg_methods)
