# monolss_nn: the MonoLSS network on LibTorch (the network issue).
# Nothing is built here yet; the target exists so that apps and tests link against the final
# module layout from the start (apps -> {geometry, nn} -> core).
add_library(monolss_nn INTERFACE)
target_link_libraries(monolss_nn INTERFACE monolss_core)
