# The build pipeline (scene -> sites -> tiles or one diagram -> merge -> ECM):
# the one layer that knows the backends, the tiler and the merge together.
add_library(tecm_pipeline STATIC distributed.cpp ecm_file.cpp pipeline.cpp tile_spool.cpp)
add_library(tecm::pipeline ALIAS tecm_pipeline)
target_link_libraries(tecm_pipeline PUBLIC tecm::backends tecm::core PRIVATE tecm::merge tecm::tiler TBB::tbb)
target_link_libraries(tecm_pipeline PUBLIC tecm::h5)
