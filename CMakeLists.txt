cmake_minimum_required(VERSION 3.20)
project(medial VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Certified medial points and medial geometry of closed triangle meshes")

option(MEDIAL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MEDIAL_BUILD_BENCH "Build the benchmarks" ON)
option(MEDIAL_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(MEDIAL_BUILD_PYTHON "Build the Python module (python/, docs/python.md)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# `make sanitize` (docs/testing.md): the library, the CLI and the tests under ASan, UBSan and
# LSan, in a build folder of their own. A UBSan report aborts (no recovery), so it fails the
# test that met it. The only project-wide flags, and only when asked for.
option(MEDIAL_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
if(MEDIAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
# `make fuzz`: libFuzzer targets (fuzz/), clang only; the corpus replay is a test either way.
option(MEDIAL_BUILD_FUZZ "Build the libFuzzer targets (clang)" OFF)

# All dependencies are Debian 12 packages (scripts/install-deps.sh); nothing is downloaded.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# Debian installs FindOpenVDB.cmake under the library's cmake folder, not CMake's.
# (It also sets BUILD_SHARED_LIBS; the library's type is stated below instead.)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB
     /usr/local/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
# The Python module builds for Debian's python3 (which has numpy), not another python3 first
# on PATH (pyenv, conda), unless one is named with -DPython3_EXECUTABLE=...; pip's build
# names its own interpreter.
if(MEDIAL_BUILD_PYTHON AND NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
# pybind11's FindPython mode reads Python_EXECUTABLE: the same interpreter.
if(MEDIAL_BUILD_PYTHON AND Python3_EXECUTABLE AND NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE ${Python3_EXECUTABLE})
endif()
# Header-only: the exact predicates' big integers (src/util/exact_predicates.cpp).
find_package(Boost REQUIRED)
# The compressed blocks of the .vtp writer (src/output/write_vtp.cpp), as VTK writes them.
find_package(ZLIB REQUIRED)

include(GNUInstallDirs)

function(medial_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                         -Wno-sign-conversion)
  if(MEDIAL_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# Shared: the level-set module below is found beside libmedial.so, in the build tree and
# installed alike.
# Every include of the library points down the pipeline (docs/architecture.md, "What each
# module may include"): checked before the library is built, every build (a fraction of a
# second); an include that points up fails the build, naming the file and the include.
add_custom_target(medial_include_order
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_include_order.cmake
  COMMENT "Checking that includes point down the pipeline (docs/architecture.md)" VERBATIM)

add_library(medial SHARED
  src/mesh/triangle_mesh.cpp
  src/mesh/model_frame.cpp
  src/mesh/read_mesh.cpp
  src/mesh/parse_obj.cpp
  src/mesh/parse_off.cpp
  src/mesh/parse_ply.cpp
  src/mesh/parse_stl.cpp
  src/mesh/triangulate_polygon.cpp
  src/mesh/validate_mesh.cpp
  src/mesh/self_intersections.cpp
  src/mesh/shell_nesting.cpp
  src/util/exact_predicates.cpp
  src/util/malloc_thresholds.cpp
  src/distance/distance_query.cpp
  src/distance/triangle_bvh.cpp
  src/distance/triangle_lanes.cpp
  src/grid/voxel_grid.cpp
  src/detect/sphere_directions.cpp
  src/detect/detect_medial_voxels.cpp
  src/sample/retract.cpp
  src/sample/medial_points.cpp
  src/sample/medial_candidate.cpp
  src/sample/lattice_sampler.cpp
  src/sample/sphere_sampler.cpp
  src/sample/memory_estimate.cpp
  src/output/write_points_ply.cpp
  src/output/atomic_file.cpp
  src/output/output_set.cpp
  src/output/write_mesh.cpp
  src/output/write_spheres.cpp
  src/output/write_medial_mesh.cpp
  src/output/write_curvature_ply.cpp
  src/output/write_vtp.cpp
  src/sheets/segment_sheets.cpp
  src/sheets/simplify_sheets.cpp
  src/sheets/medial_mesh.cpp
  src/sheets/medial_curve_points.cpp
  src/curvature/medial_curvature.cpp
  src/curvature/map_curvature_to_mesh.cpp
  src/curvature/canal_curvature.cpp
  src/curvature/spoke_jet.cpp
  src/curvature/boundary_curvature.cpp
  src/curvature/jet_curvature.cpp
  src/reconstruct/sphere_union.cpp
  src/reconstruct/ball_union_band.cpp
  src/reconstruct/level_set_backend.cpp
  src/curvature/vertex_curvature.cpp
  src/curvature/rusinkiewicz_curvature.cpp
  src/curvature/curvature_colour.cpp
  src/verify/check_bvh.cpp
  src/verify/check_points.cpp
  src/verify/read_points_ply.cpp
  src/pipeline/load_mesh.cpp
  src/pipeline/medial_run.cpp
  src/pipeline/validation_report.cpp
  src/pipeline/file_order_curvature.cpp
)
add_library(medial::medial ALIAS medial)
target_compile_features(medial PUBLIC cxx_std_17)
add_dependencies(medial medial_include_order)
target_include_directories(medial
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(medial PRIVATE embree TBB::tbb Boost::headers nlohmann_json::nlohmann_json ZLIB::ZLIB
                      ${CMAKE_DL_LIBS})
target_compile_definitions(medial PRIVATE MEDIAL_VERSION="${PROJECT_VERSION}")
# Version policy (docs/cmake.md): before 1.0 a minor release may break the API and the ABI,
# so the soname carries major.minor (libmedial.so.0.1) and find_package(medial 0.1) accepts
# 0.1.y only (SameMinorVersion below); from 1.0 on, the major version alone.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(MEDIAL_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  set(MEDIAL_VERSION_COMPATIBILITY SameMinorVersion)
else()
  set(MEDIAL_SOVERSION ${PROJECT_VERSION_MAJOR})
  set(MEDIAL_VERSION_COMPATIBILITY SameMajorVersion)
endif()
set_target_properties(medial PROPERTIES POSITION_INDEPENDENT_CODE ON
                      VERSION ${PROJECT_VERSION} SOVERSION ${MEDIAL_SOVERSION})

# The level-set module: the only code that links OpenVDB, loaded by the union of spheres on
# first use (src/reconstruct/level_set.h), because linking OpenVDB costs every process about
# 66 ms of symbol binding at start. Built with the library, into the same folder.
add_library(medial_level_set MODULE src/reconstruct/openvdb_level_set.cpp)
target_include_directories(medial_level_set PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(medial_level_set PRIVATE cxx_std_17)
target_link_libraries(medial_level_set PRIVATE OpenVDB::openvdb TBB::tbb)
# Default visibility: with hidden symbols the module's copies of OpenVDB's template statics
# split from libopenvdb's, and openvdb::initialize() crashes.
set_target_properties(medial_level_set PROPERTIES
  PREFIX "lib" OUTPUT_NAME medial_level_set
  LIBRARY_OUTPUT_DIRECTORY $<TARGET_FILE_DIR:medial>)
medial_set_warnings(medial_level_set)
# Whoever builds the library gets a working union of spheres.
add_dependencies(medial medial_level_set)
if(MEDIAL_SANITIZE)
  # OpenVDB's templates take half an hour to compile under ASan on two cores; the module is a
  # thin wrapper around them (src/reconstruct/level_set.h), so it is built uninstrumented and
  # runs beside the instrumented code (ASan's runtime is the process's).
  target_compile_options(medial_level_set PRIVATE -fno-sanitize=all)
endif()
# No fused multiply-adds, whatever -march a user adds: the four-at-a-time distance kernels
# (src/distance/triangle_lanes.cpp) are bit-identical to the scalar test only if neither is
# contracted, and the same bytes on every machine need the same rounding.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(medial PRIVATE -ffp-contract=off)
  target_compile_options(medial_level_set PRIVATE -ffp-contract=off)
  # Square roots without errno in the kernels: the same correctly rounded result, and no
  # library call on the lanes' path.
  set_source_files_properties(src/distance/triangle_lanes.cpp src/distance/triangle_bvh.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
medial_set_warnings(medial)

# `medial view` (docs/viewer.md) inlines three.js into the pages it writes: Debian's
# libjs-three (r111), embedded into the binary here with the page's own template and script,
# so that neither the CLI nor the page needs a file or the network at run time.
set(MEDIAL_THREE_JS_DIR /usr/share/javascript/three CACHE PATH
    "Folder of three.js r111 (three.min.js, examples/js/controls/OrbitControls.js): Debian's libjs-three")
set(MEDIAL_VIEW_ASSET_NAMES view_html view_js three_min_js orbit_controls_js three_licence)
set(MEDIAL_VIEW_ASSET_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/apps/medial/viewer/view.html
  ${CMAKE_CURRENT_SOURCE_DIR}/apps/medial/viewer/view.js
  ${MEDIAL_THREE_JS_DIR}/three.min.js
  ${MEDIAL_THREE_JS_DIR}/examples/js/controls/OrbitControls.js
  ${CMAKE_CURRENT_SOURCE_DIR}/third_party/three/LICENSE)
foreach(asset IN LISTS MEDIAL_VIEW_ASSET_FILES)
  if(NOT EXISTS ${asset})
    message(FATAL_ERROR "medial view needs ${asset}: install Debian's libjs-three (scripts/install-deps.sh), "
                        "or set MEDIAL_THREE_JS_DIR to a folder with three.js r111")
  endif()
endforeach()
set(MEDIAL_VIEW_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.cpp)
add_custom_command(OUTPUT ${MEDIAL_VIEW_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${MEDIAL_VIEW_ASSETS} "-DNAMES=${MEDIAL_VIEW_ASSET_NAMES}"
          "-DFILES=${MEDIAL_VIEW_ASSET_FILES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${MEDIAL_VIEW_ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the viewer's page, script and three.js"
  VERBATIM)

add_executable(medial_cli
  apps/medial/main.cpp
  apps/medial/validate_command.cpp
  apps/medial/points_command.cpp
  apps/medial/spheres_command.cpp
  apps/medial/curvature_command.cpp
  apps/medial/check_command.cpp
  apps/medial/batch_command.cpp
  apps/medial/batch_plan.cpp
  apps/medial/batch_run.cpp
  apps/medial/medial_pipeline.cpp
  apps/medial/cli_support.cpp
  apps/medial/view_command.cpp
  apps/medial/view_ply.cpp
  ${MEDIAL_VIEW_ASSETS}
)
# Installed, the program finds libmedial.so in the prefix's library folder wherever the
# prefix is.
set_target_properties(medial_cli PROPERTIES OUTPUT_NAME medial
                      INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(medial_cli PRIVATE medial::medial TBB::tbb CLI11::CLI11
                      nlohmann_json::nlohmann_json)
target_compile_definitions(medial_cli PRIVATE MEDIAL_VERSION="${PROJECT_VERSION}")
# src/util/format_number.h: the messages format numbers as the library's do.
target_include_directories(medial_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
medial_set_warnings(medial_cli)

# The installed package (docs/cmake.md; tested by tests/consumer/): medial::medial and
# medial::medial_cli for find_package, and medial.pc for pkg-config.
install(TARGETS medial medial_cli EXPORT medialTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
# Beside libmedial.so, where level_set_backend() looks for it.
install(TARGETS medial_level_set LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/medial DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

include(CMakePackageConfigHelpers)
set(MEDIAL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/medial)
install(EXPORT medialTargets NAMESPACE medial:: DESTINATION ${MEDIAL_CMAKE_DIR})
configure_package_config_file(cmake/medialConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/medialConfig.cmake
                              INSTALL_DESTINATION ${MEDIAL_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/medialConfigVersion.cmake
                                 COMPATIBILITY ${MEDIAL_VERSION_COMPATIBILITY})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/medialConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/medialConfigVersion.cmake
        DESTINATION ${MEDIAL_CMAKE_DIR})

# medial.pc names the prefix the files go to, which `cmake --install --prefix` may change
# after configuring, so the install step writes it. Relative folders become ${prefix}/...
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(MEDIAL_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  set(MEDIAL_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(MEDIAL_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
else()
  set(MEDIAL_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
install(CODE "
  set(MEDIAL_PC_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
  set(MEDIAL_PC_LIBDIR [[${MEDIAL_PC_LIBDIR}]])
  set(MEDIAL_PC_INCLUDEDIR [[${MEDIAL_PC_INCLUDEDIR}]])
  set(MEDIAL_PC_VERSION [[${PROJECT_VERSION}]])
  set(MEDIAL_PC_DESCRIPTION [[${PROJECT_DESCRIPTION}]])
  configure_file([[${CMAKE_CURRENT_SOURCE_DIR}/cmake/medial.pc.in]] [[${CMAKE_CURRENT_BINARY_DIR}/medial.pc]] @ONLY)")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/medial.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Not under the sanitizers: an instrumented extension needs ASan's runtime preloaded into
# Python (docs/testing.md).
if(MEDIAL_BUILD_PYTHON AND NOT MEDIAL_SANITIZE)
  set(PYBIND11_FINDPYTHON ON)
  add_subdirectory(python)
endif()
if(MEDIAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MEDIAL_BUILD_TESTS OR MEDIAL_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MEDIAL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
