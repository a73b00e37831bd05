# kart_models: kart parameters, the acceleration-model interface, the nominal model and the
# spatial dynamics; with the GP issue, the GP models.
kart_add_library(kart_models
  SOURCES kart_params.cpp nominal_model.cpp spatial_dynamics.cpp gaussian_process.cpp
          local_gp.cpp
  DEPS kart_tracks kart_common Eigen3::Eigen)
