# monolss_geometry: the Ceres refinement of 3D boxes (the refinement issue).
# Nothing is built here yet; the target exists so that apps and tests link against the final
# module layout from the start (apps -> {geometry, nn} -> core).
add_library(monolss_geometry INTERFACE)
target_link_libraries(monolss_geometry INTERFACE monolss_core)
