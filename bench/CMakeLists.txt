# Benchmarks print tables; they are never run as tests. See bench/README.md.

# Google Benchmark microbenchmarks of DistanceQuery and RETRACT (ns per call), and of the
# union's band (ms per union).
find_package(benchmark REQUIRED)
add_executable(medial_microbench bench_distance_query.cpp bench_retract.cpp bench_ball_union_band.cpp)
target_link_libraries(medial_microbench PRIVATE medial::medial benchmark::benchmark
                      benchmark::benchmark_main TBB::tbb)
# The pipeline's private constants (src/detect/candidate_cap.h), so the bench uses the same cap.
target_include_directories(medial_microbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(medial_microbench PRIVATE MEDIAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
medial_set_warnings(medial_microbench)

# The curvature bench (docs/curvature.md): every curvature method against closed forms on the
# analytic solids of tests/support, whose truths do not use the library.
add_executable(medial_curvature_bench curvature_accuracy.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/analytic_shapes.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/curvature_shapes.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/oracles.cpp)
target_include_directories(medial_curvature_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(medial_curvature_bench PRIVATE medial::medial TBB::tbb)
medial_set_warnings(medial_curvature_bench)

# The self-intersection bench (docs/validation.md): exact pair finding on ~1 M triangles.
add_executable(medial_self_intersections_bench self_intersections_bench.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/analytic_shapes.cpp)
target_include_directories(medial_self_intersections_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests
                           ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(medial_self_intersections_bench PRIVATE MEDIAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(medial_self_intersections_bench PRIVATE medial::medial TBB::tbb)
medial_set_warnings(medial_self_intersections_bench)

# A fixed 2-thread CPU workload: benches time it beside their runs and quote ratios to it.
find_package(Threads REQUIRED)
add_executable(medial_calibration calibration.cpp)
target_link_libraries(medial_calibration PRIVATE Threads::Threads)
medial_set_warnings(medial_calibration)

# The shrinking-ball peer (docs/performance.md, "Against the shrinking ball"): Ma, Bae and
# Choi's algorithm as masbcpp runs it, over nanoflann's k-d tree (header-only, Debian's
# libnanoflann-dev), beside `medial points` in bench/shrinking_ball.py.
find_package(nanoflann REQUIRED)
add_executable(medial_shrinking_ball_bench shrinking_ball.cpp)
target_link_libraries(medial_shrinking_ball_bench PRIVATE medial::medial nanoflann::nanoflann TBB::tbb)
medial_set_warnings(medial_shrinking_ball_bench)
