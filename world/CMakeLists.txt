uavrhc_add_library(world
  SOURCES
    city_generator.cpp
    collision_check.cpp
    cover_measure.cpp
    file_io.cpp
    footprint_cover.cpp
    mesh.cpp
    mesh_import.cpp
    obstacle_boxes.cpp
    scene.cpp
    terrain.cpp
    trajectory.cpp
  HEADERS
    city_generator.h
    collision_check.h
    cover_measure.h
    error.h
    file_io.h
    footprint_cover.h
    mesh.h
    mesh_import.h
    obstacle_boxes.h
    scene.h
    terrain.h
    trajectory.h
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt fcl ccd assimp::assimp)
