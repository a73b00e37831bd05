# kart_sim: the Bullet plant (double precision), its sensors and the sim vehicle interface.
# Built only when Bullet is found; Bullet's flags stay private to this library.
kart_add_library(kart_sim
  SOURCES tyre.cpp sim_config.cpp kart_plant.cpp sensors.cpp sim_vehicle.cpp open_loop.cpp
  DEPS kart_controller kart_models kart_tracks kart_common
  PRIVATE_DEPS PkgConfig::BULLET64)
