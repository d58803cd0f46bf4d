# Sweeps (issue 14): the spec, plan ids, snakemake locally and on a local Slurm, the database,
# `run --patch`, and the OMPL peer. Real snakemake, slurm, CBC and OMPL; skipped (exit 77)
# where a package is absent.
find_package(SQLite3 REQUIRED)
uavrhc_add_test(sweep_test SOURCES sweep_test.cpp
                LIBS uavrhc::world nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_definitions(sweep_test PRIVATE UAVRHC_EXE="$<TARGET_FILE:uavrhc>"
                           UAVRHC_SLURM_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/slurm-local.sh")
add_dependencies(sweep_test uavrhc)
if(TARGET uavrhc_ompl)
  target_compile_definitions(sweep_test PRIVATE UAVRHC_OMPL_EXE="$<TARGET_FILE:uavrhc_ompl>")
  add_dependencies(sweep_test uavrhc_ompl)
endif()
