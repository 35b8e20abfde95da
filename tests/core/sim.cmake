list(APPEND XG_CORE_TESTS core/sim/test_sim.cpp)
