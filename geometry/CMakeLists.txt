# monolss_geometry: the Ceres refinement of 3D boxes (see docs/refinement.md).
add_library(monolss_geometry
  depth_mixture_cost.cc
  object_priors.cc
  refine_options.cc
  refiner.cc
)
target_link_libraries(monolss_geometry PUBLIC monolss_core PRIVATE Ceres::ceres fmt::fmt)
