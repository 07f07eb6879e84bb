fvg_add_app(NAME fvg-render SOURCES main.cpp DEPS fvg_sim)
