uavrhc_add_library(world
  SOURCES
    city_generator.cpp
    collision_check.cpp
    file_io.cpp
    internal/gltf_reader.cpp
    internal/json_limits.cpp
    kinematics.cpp
    mesh.cpp
    mesh_import.cpp
    obstacle_boxes.cpp
    scene.cpp
    trajectory.cpp
  HEADERS
    city_generator.h
    collision_check.h
    error.h
    file_io.h
    kinematics.h
    mesh.h
    mesh_import.h
    obstacle_boxes.h
    scene.h
    trajectory.h
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt fcl ccd assimp::assimp)
