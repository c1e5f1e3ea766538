// sim_tests is built from tests/sim/*_test.cpp only; this file links the test allocation
// counter (tests/support/alloc_counter.h) into it so twin code can be checked for zero
// allocations per step. If tests/CMakeLists.txt ever adds support/alloc_counter.cpp to
// sim_tests, delete this file (the symbols would be defined twice).
#include "tests/support/alloc_counter.cpp"  // NOLINT(bugprone-suspicious-include)
