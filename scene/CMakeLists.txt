add_library(scene STATIC
  camera.cpp
  lights.cpp
  materials.cpp
  embree_scene.cpp
  skin_surface.cpp
)
target_link_libraries(scene PUBLIC skel embree TBB::tbb)
