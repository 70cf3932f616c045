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
)
target_link_libraries(skel PUBLIC glm::glm skelray_warnings)
