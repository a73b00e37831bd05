# kart_controller: the vehicle interface (what the controller sees of the world) and, with
# the NMPC issues, the OCP, integrators, solvers and the NMPC loop. Never Bullet, GL or ROS.
kart_add_library(kart_controller SOURCES vehicle_interface.cpp DEPS kart_models)
