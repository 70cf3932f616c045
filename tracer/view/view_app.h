// `skelray view`: the window around a ViewSession (GLFW, OpenGL to show
// the image, Dear ImGui for the panel).
#pragma once

#include <string>
#include <vector>

#include "tracer/view/viewer.h"

namespace tracer {

struct ViewOptions {
  std::vector<std::string> files = {};  // shown one after another (N / P keys)
  ViewSettings settings = {};
  std::string screenshot = {};  // save the window's pixels here after `after` passes, then quit
  int after = 16;               // (0: the first full pass; never the preview)
  std::string script = {};      // a view script (viewer.h) run in the window
  bool no_ui = false;           // start with the panel hidden (H toggles it)
  bool quiet = false;
};

// Opens the window and runs until it is closed, the script quits or the
// screenshot is saved. Exit codes as for render: 2 for input that cannot
// be read (the first file, the script), 1 for a window that cannot open or
// a write that fails.
int run_view(const ViewOptions& options);

}  // namespace tracer
