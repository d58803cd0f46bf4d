uavrhc_add_test(world_scene_test SOURCES scene_test.cpp trajectory_test.cpp LIBS uavrhc::world)
uavrhc_add_test(world_mesh_import_test SOURCES mesh_import_test.cpp obstacle_boxes_test.cpp
  LIBS uavrhc::world assimp::assimp)
uavrhc_add_test(world_collision_check_test SOURCES collision_check_test.cpp LIBS uavrhc::world)
