# kart_models: kart parameters and, with the NMPC and GP issues, the nominal model, the
# spatial dynamics and the GP models.
kart_add_library(kart_models
  SOURCES kart_params.cpp
  DEPS kart_tracks kart_common)
