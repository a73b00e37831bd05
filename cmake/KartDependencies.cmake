# Finds every third-party dependency once, as imported targets. All come from Debian 12
# packages (scripts/setup.sh installs them; docs/dependencies.md says how each is found).

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)

find_package(CLI11 REQUIRED)  # the kart command line and the ROS nodes

if(KART_BUILD_TESTS)
  find_package(GTest REQUIRED)
  if(KART_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
  endif()
endif()

# Optional parts. The deployment build (preset `deploy`) switches them off with
# CMAKE_DISABLE_FIND_PACKAGE_Bullet=ON and KART_WITH_RENDER=OFF, which proves that the
# controller stack needs neither Bullet nor OpenGL.
# Bullet: CMake's FindBullet module finds the package; we link the double-precision
# libraries that pkg-config describes (bullet-float64), never mixing them with the
# single-precision ones.
find_package(Bullet QUIET)
set(KART_HAVE_BULLET OFF)
if(Bullet_FOUND OR BULLET_FOUND)
  pkg_check_modules(BULLET64 QUIET IMPORTED_TARGET bullet-float64)
  if(BULLET64_FOUND)
    set(KART_HAVE_BULLET ON)
  endif()
endif()

option(KART_WITH_RENDER "Build the OSMesa off-screen renderer (render/)" ON)
set(KART_HAVE_OSMESA OFF)
if(KART_WITH_RENDER)
  pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
  pkg_check_modules(STB QUIET IMPORTED_TARGET stb)
  if(OSMESA_FOUND AND STB_FOUND)
    set(KART_HAVE_OSMESA ON)
  endif()
endif()

# ROS 1 (the real kart's middleware): the adapter in controller/hardware/ros and the
# simulator's node. catkin's CMake files run Python with catkin_pkg, which only Debian's
# interpreter has (a python3 first on the PATH, e.g. pyenv's, lacks it). A missing or
# broken ROS leaves the adapter out, nothing else.
option(KART_WITH_ROS "Build the ROS 1 adapter when roscpp is found" ON)
set(KART_HAVE_ROS OFF)
if(KART_WITH_ROS AND EXISTS /usr/lib/x86_64-linux-gnu/cmake/roscpp/roscppConfig.cmake)
  if(EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for catkin's CMake files")
  endif()
  find_package(roscpp CONFIG QUIET)
  find_package(nav_msgs CONFIG QUIET)
  find_package(sensor_msgs CONFIG QUIET)
  find_package(std_msgs CONFIG QUIET)
  if(roscpp_FOUND AND nav_msgs_FOUND AND sensor_msgs_FOUND AND std_msgs_FOUND)
    set(KART_HAVE_ROS ON)
    add_library(kart_ros_deps INTERFACE)
    target_include_directories(kart_ros_deps SYSTEM INTERFACE ${roscpp_INCLUDE_DIRS})
    target_link_libraries(kart_ros_deps INTERFACE ${roscpp_LIBRARIES})
  endif()
endif()
