fvg_add_app(NAME fvg-refine-poses SOURCES main.cpp DEPS fvg_calib fvg_io)
