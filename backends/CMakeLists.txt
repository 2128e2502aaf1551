# The backend interface and its implementations: boost, cgal, gpu (EGL; GL
# entry points come from eglGetProcAddress, so only libEGL is linked).
add_library(tecm_backends STATIC
  backend.cpp
  one_point.cpp
  validate.cpp
  boost/boost_backend.cpp
  gpu/assemble.cpp
  gpu/gl_context.cpp
  gpu/gpu_backend.cpp)
add_library(tecm::backends ALIAS tecm_backends)
# CGAL compiles slowly: its one translation unit is a library of its own.
add_library(tecm_backend_cgal STATIC cgal/cgal_backend.cpp)
target_link_libraries(tecm_backend_cgal PUBLIC tecm::core PRIVATE CGAL::CGAL ${TECM_GMP_LIBRARY} ${TECM_MPFR_LIBRARY})
target_link_libraries(tecm_backends PUBLIC tecm::core PRIVATE Boost::headers tecm_backend_cgal OpenGL::EGL TBB::tbb
  ${TECM_GMPXX_LIBRARY} ${TECM_GMP_LIBRARY})

