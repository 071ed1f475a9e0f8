# A policy that breaks its slot's contract gets one readable error naming the
# missing member (consensus/*/contract.hpp): the compiler is run on such a file
# and its output must carry the contract's message.
get_target_property(_eigen_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(_contract_flags -std=c++17 -fsyntax-only -I${PROJECT_SOURCE_DIR}/include)
foreach(_d IN LISTS _eigen_dirs)
  list(APPEND _contract_flags -I${_d})
endforeach()
add_test(NAME contract_scorer_without_finish
         COMMAND ${CMAKE_CXX_COMPILER} ${_contract_flags} ${CMAKE_CURRENT_SOURCE_DIR}/scorer_without_finish.cpp)
set_tests_properties(contract_scorer_without_finish PROPERTIES
  PASS_REGULAR_EXPRESSION "a Scorer needs `Score finish\\(const Accumulator&, float\\* all_residuals, std::size_t n\\) const`")
