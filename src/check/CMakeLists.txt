# The independent checker (GMP rationals for Held's measure; MPFR for its floor).
add_library(tecm_check STATIC checker.cpp diff.cpp floor.cpp)
add_library(tecm::check ALIAS tecm_check)
target_link_libraries(tecm_check PUBLIC tecm::h5 tecm::core PRIVATE tecm::tiler ${TECM_GMP_LIBRARY} gmpxx ${TECM_MPFR_LIBRARY})
