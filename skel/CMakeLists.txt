add_library(skel STATIC
  diagnostic.cpp
  input_file.cpp
  text_lexer.cpp
  parser_support.cpp
  skel_parser.cpp
  skeleton.cpp
  pose.cpp
  forward_kinematics.cpp
  drawn_shape.cpp
  animation.cpp
  skin.cpp
  bvh_parser.cpp
  bvh_import.cpp
)
target_link_libraries(skel PUBLIC glm::glm skelray_warnings)
# Position-independent, so the media module (tracer/CMakeLists.txt) can
# link it too; without semantic interposition the code is as it is in the
# program, calls bound and inlined.
set_target_properties(skel PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(skel PRIVATE -fno-semantic-interposition)
