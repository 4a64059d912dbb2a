# Instruction counts per call (valgrind --tool=callgrind): the workload program; `run` builds
# it, runs callgrind and prints the table (docs/flight-integration.md).
add_executable(bench_callgrind_models bench_callgrind_models.cpp)
target_link_libraries(bench_callgrind_models PRIVATE dosekit::flight)
