fvg_add_app(NAME fvg-import SOURCES main.cpp DEPS fvg_import)
