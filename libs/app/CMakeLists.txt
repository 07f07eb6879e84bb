fvg_add_library(NAME fvg_app
  SOURCES src/app.cpp
  DEPS fvg_core CLI11::CLI11)
