uavrhc_add_test(world_scene_test SOURCES scene_test.cpp trajectory_test.cpp
  LIBS uavrhc::planner uavrhc::world)
uavrhc_add_test(world_mesh_import_test SOURCES mesh_import_test.cpp obstacle_boxes_test.cpp
  LIBS uavrhc::planner uavrhc::world assimp::assimp)
uavrhc_add_test(world_collision_check_test SOURCES collision_check_test.cpp LIBS uavrhc::world)
# Issue 34: verification against open and closed solids, by the covers' rule.
uavrhc_add_test(world_verification_property_test SOURCES verification_property_test.cpp
  LIBS uavrhc::world)
# Issue 11: footprint covers, their lower bound, terrain, malformed meshes. Real-data cases
# skip (support/skip.h: exit 77) when ../shared/data/cities is absent.
add_executable(world_cover_test footprint_cover_test.cpp terrain_test.cpp)
target_link_libraries(world_cover_test PRIVATE uavrhc_test_main uavrhc::planner uavrhc::world)
uavrhc_set_warnings(world_cover_test)
target_compile_definitions(world_cover_test PRIVATE
  UAVRHC_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  UAVRHC_SHARED_DATA_DIR="${UAVRHC_SHARED_DATA_DIR}")
catch_discover_tests(world_cover_test TEST_PREFIX "world_cover_test: "
  PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
