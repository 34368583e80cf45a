# Seeded random KRL motion programs run through the real `krcell run --fast`, with the trace
# properties of issue 4 checked every IPO cycle (docs/motion.md, "Random programs").
add_executable(krcell_motion_random main.cpp generate.cpp check.cpp)
target_link_libraries(krcell_motion_random PRIVATE krcell_motion krcell_warnings)
add_dependencies(krcell_motion_random krcell)  # the tests run the built krcell
target_compile_definitions(krcell_motion_random
                           PRIVATE KRCELL_ROBOTS_DIR="${KRCELL_SOURCE_DIR}/configs/robots")

# Moderate count for every test run (well under a minute); thousands in the soak label.
add_test(NAME motion_random.programs
         COMMAND krcell_motion_random --krcell $<TARGET_FILE:krcell> --count 30 --seed 1
                 --robot kr6-2 --robot kr6-r900-sixx)
set_tests_properties(motion_random.programs PROPERTIES TIMEOUT 120)
add_test(NAME motion_random.soak
         COMMAND krcell_motion_random --krcell $<TARGET_FILE:krcell> --count 2000 --seed 1000
                 --robot kr6-2 --robot kr6-r900-sixx --robot kr16-2 --robot kr210-r2700-2)
set_tests_properties(motion_random.soak PROPERTIES LABELS soak TIMEOUT 3600)
