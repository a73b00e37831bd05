# kart_controller: the vehicle interface (what the controller sees of the world), the OCP
# (grid, cost, bounds), the RK4 shooting map, the solver interface and its Ipopt back-end,
# the GP interval models of the LbNMPC, and the NMPC loop. Never Bullet, GL or ROS.
# The cost terms (controller/cost_term.h): one file each, found by name.
file(GLOB KART_COST_TERMS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/costs/*.cpp)
kart_add_library(kart_controller
  SOURCES vehicle_interface.cpp rk4.cpp ocp.cpp ocp_solver.cpp ipopt_solver.cpp
          rti_solver.cpp gp_interval_models.cpp online_learner.cpp nmpc.cpp controller_stack.cpp
          ${KART_COST_TERMS}
  DEPS kart_models kart_tracks kart_common
  PRIVATE_DEPS PkgConfig::IPOPT)

# kart_hardware: what puts the controller on the real kart without any middleware: the
# safety supervisor, the supervised control loop, the data set recorder, fault injection
# and real-time scheduling (the ROS node is built on them).
kart_add_library(kart_hardware
  SOURCES hardware/safety_supervisor.cpp hardware/supervised_loop.cpp hardware/dataset_recorder.cpp
          hardware/realtime.cpp
  DEPS kart_controller kart_common)

# The ROS 1 adapter (when roscpp is found): the vehicle interface over ROS topics and the
# kart's node. Built in the deploy preset too.
if(KART_HAVE_ROS)
  kart_add_library(kart_ros_vehicle SOURCES hardware/ros/ros_vehicle.cpp hardware/ros/ros_plant_endpoint.cpp
    DEPS kart_controller kart_ros_deps)
  # The generated ROS 1 message headers use std::allocator<void>::rebind, which C++20
  # removed: the one file that includes them is C++17.
  set_target_properties(kart_ros_vehicle PROPERTIES CXX_STANDARD 17)
  add_executable(kart_node hardware/ros/kart_node.cpp)
  target_link_libraries(kart_node PRIVATE kart_ros_vehicle kart_hardware kart_common CLI11::CLI11)
  kart_set_warnings(kart_node)
endif()
