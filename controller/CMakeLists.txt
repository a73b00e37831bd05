# kart_controller: the vehicle interface (what the controller sees of the world), the OCP
# (grid, cost, bounds), the RK4 shooting map, the solver interface and its Ipopt back-end,
# the GP interval models of the LbNMPC, and the NMPC loop. Never Bullet, GL or ROS.
kart_add_library(kart_controller
  SOURCES vehicle_interface.cpp rk4.cpp ocp.cpp ocp_solver.cpp ipopt_solver.cpp
          rti_solver.cpp gp_interval_models.cpp nmpc.cpp controller_stack.cpp
  DEPS kart_models kart_tracks kart_common
  PRIVATE_DEPS PkgConfig::IPOPT)

# kart_hardware: what puts the controller on the real kart without any middleware: the
# safety supervisor and the supervised control loop (the ROS node is built on them).
kart_add_library(kart_hardware
  SOURCES hardware/safety_supervisor.cpp hardware/supervised_loop.cpp
  DEPS kart_controller kart_common)
