# kart_sim: the Bullet plant (double precision), its sensors and the sim vehicle interface.
# Built only when Bullet is found; Bullet's flags stay private to this library.
kart_add_library(kart_sim
  SOURCES tyre.cpp sim_config.cpp kart_plant.cpp sensors.cpp sim_vehicle.cpp open_loop.cpp
  DEPS kart_controller kart_models kart_tracks kart_common
  PRIVATE_DEPS PkgConfig::BULLET64)

# The simulator behind the kart's ROS topics (with the ROS adapter), for end-to-end tests of
# the deployed kart_node.
if(KART_HAVE_ROS)
  add_executable(kart_sim_node ros/kart_sim_node.cpp)
  target_link_libraries(kart_sim_node PRIVATE kart_sim kart_ros_vehicle kart_common CLI11::CLI11
                                              nlohmann_json::nlohmann_json)
  kart_set_warnings(kart_sim_node)
endif()
