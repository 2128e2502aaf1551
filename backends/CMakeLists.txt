# The backend interface and its implementations (boost; cgal and gpu later).
add_library(tecm_backends STATIC
  backend.cpp
  boost/boost_backend.cpp)
add_library(tecm::backends ALIAS tecm_backends)
target_link_libraries(tecm_backends PUBLIC tecm::core PRIVATE Boost::headers)

# The single-tile pipeline (scene -> sites -> diagram -> ECM) stands on the backends.
add_library(tecm_pipeline STATIC ${PROJECT_SOURCE_DIR}/src/pipeline.cpp)
add_library(tecm::pipeline ALIAS tecm_pipeline)
target_link_libraries(tecm_pipeline PUBLIC tecm::backends tecm::core PRIVATE TBB::tbb)
