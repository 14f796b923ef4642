# walkman_msgs: a standard ament_cmake ROS 2 interface package.
#
# Two ways to build it:
#   * a stock ROS 2 Jazzy install: `colcon build --packages-select walkman_msgs` (nothing special);
#   * from the PyPI ROS wheels: `pip install .` (scikit-build-core, see pyproject.toml), which sets
#     SKBUILD and installs into the Python environment's root (venv/lib, venv/share, site-packages).
cmake_minimum_required(VERSION 3.16)
project(walkman_msgs)

if(SKBUILD)
  # The ROS CMake packages live in the prefix holding the PyPI wheels: the venv root, or pip's
  # isolated build-env overlay. rosidl_adapter is pure Python and sits in
  # <prefix>/lib/pythonX.Y/site-packages/rosidl_adapter/, so its location names the prefix.
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  execute_process(
    COMMAND "${Python3_EXECUTABLE}" -c
      "import pathlib, rosidl_adapter; print(pathlib.Path(rosidl_adapter.__file__).resolve().parents[4])"
    OUTPUT_VARIABLE WALKMAN_ROS_PREFIX
    OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE _walkman_rc)
  if(NOT _walkman_rc EQUAL 0 OR NOT EXISTS "${WALKMAN_ROS_PREFIX}/share/ament_cmake/cmake")
    message(FATAL_ERROR
      "walkman_msgs: no ROS prefix found from rosidl_adapter ('${WALKMAN_ROS_PREFIX}'); "
      "the build requirements of pyproject.toml (ros-jazzy-* wheels) are missing")
  endif()
  message(STATUS "walkman_msgs: ROS prefix from the PyPI wheels: ${WALKMAN_ROS_PREFIX}")
  list(PREPEND CMAKE_PREFIX_PATH "${WALKMAN_ROS_PREFIX}")
  # ament_index (used by rosidl to find the type supports) reads this variable, not CMAKE_PREFIX_PATH.
  if(DEFINED ENV{AMENT_PREFIX_PATH} AND NOT "$ENV{AMENT_PREFIX_PATH}" STREQUAL "")
    set(ENV{AMENT_PREFIX_PATH} "${WALKMAN_ROS_PREFIX}:$ENV{AMENT_PREFIX_PATH}")
  else()
    set(ENV{AMENT_PREFIX_PATH} "${WALKMAN_ROS_PREFIX}")
  endif()
endif()

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

# Every .msg file in msg/ (re-globbed at build time when files are added or removed).
file(GLOB _walkman_msg_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg")
list(SORT _walkman_msg_files)
if(NOT _walkman_msg_files)
  message(FATAL_ERROR "walkman_msgs: no .msg files in ${CMAKE_CURRENT_SOURCE_DIR}/msg")
endif()

rosidl_generate_interfaces(${PROJECT_NAME}
  ${_walkman_msg_files}
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

# The PyPI wheels' exported *__rosidl_generator_py targets carry the wheel builder's Python and
# NumPy include directories (/opt/python/...), which do not exist here: swap them for this
# interpreter's. A no-op for a stock ROS install, whose targets have no such entries.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
set(_walkman_imported_targets)
if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.21)
  get_directory_property(_walkman_imported_targets IMPORTED_TARGETS)
endif()
foreach(_dep builtin_interfaces std_msgs geometry_msgs)
  list(APPEND _walkman_imported_targets "${_dep}::${_dep}__rosidl_generator_py")
endforeach()
list(REMOVE_DUPLICATES _walkman_imported_targets)
foreach(_target IN LISTS _walkman_imported_targets)
  if(NOT TARGET "${_target}")
    continue()
  endif()
  get_target_property(_dirs "${_target}" INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _dirs)
    continue()
  endif()
  set(_kept)
  set(_dropped FALSE)
  foreach(_dir IN LISTS _dirs)
    if(_dir MATCHES "^/opt/python/")
      set(_dropped TRUE)
    else()
      list(APPEND _kept "${_dir}")
    endif()
  endforeach()
  if(_dropped)
    list(APPEND _kept ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
    set_target_properties("${_target}" PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()

if(SKBUILD)
  # ament_cmake_python also installs setuptools egg-info metadata for the generated Python
  # package; in a wheel that would sit beside the wheel's own dist-info under the same name.
  install(CODE "file(REMOVE_RECURSE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${PYTHON_INSTALL_DIR}/${PROJECT_NAME}-${walkman_msgs_VERSION}-py${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}.egg-info\")")
endif()
