fvg_add_app(NAME fvg-silhouettes SOURCES main.cpp DEPS fvg_recon fvg_silhouette fvg_io)
