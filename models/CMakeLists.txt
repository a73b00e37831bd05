# kart_models: kart parameters, the acceleration-model interface, the nominal model, the
# spatial dynamics, and the GPs (dense, Subset of Data, nearest-neighbour local, model file).
kart_add_library(kart_models
  SOURCES kart_params.cpp nominal_model.cpp spatial_dynamics.cpp gaussian_process.cpp
          local_gp.cpp gp_model_file.cpp rts_smoother.cpp dataset.cpp
          causal_targets.cpp online_gp.cpp rear_grip_estimate.cpp
  DEPS kart_tracks kart_common Eigen3::Eigen nlohmann_json::nlohmann_json)
