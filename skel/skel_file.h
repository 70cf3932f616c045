// The parse tree of a .skel file: joints as written, in file order, with locations.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "skel/diagnostic.h"

namespace skel {

enum class JointType { kBall, kHinge, kPrismatic, kFixed, kFree };

// The six degrees of freedom a joint may have, in the order DOF arrays use.
enum Dof { kRotX = 0, kRotY, kRotZ, kTransX, kTransY, kTransZ, kDofCount };

// The file's keyword for a joint type ("balljoint", ...).
const char* joint_type_keyword(JointType type);

// Three numbers given after a keyword, or not given at all.
struct Vec3Field {
  bool given = false;
  SourceLoc loc = {};
  std::array<double, 3> value = {0, 0, 0};
};

// A `min max` pair given after a limit keyword, as written (maybe max first).
struct RangeField {
  bool given = false;
  SourceLoc loc = {};
  double first = 0;
  double second = 0;
};

// Nine numbers given after `orient` (a 3x3 matrix written row by row), or none.
struct Mat3Field {
  bool given = false;
  SourceLoc loc = {};
  std::array<double, 9> rows = {1, 0, 0, 0, 1, 0, 0, 0, 1};
};

// One `activateDOF` line.
struct ActivatedDof {
  Dof dof = kRotX;
  SourceLoc loc = {};
};

// One joint as written. `parent` indexes the enclosing joint in the same
// vector (-1 for a top-level joint); file order puts parents first.
struct JointNode {
  JointType type = JointType::kBall;
  std::string name = {};  // empty where the file gives none
  SourceLoc loc = {};     // of the joint keyword
  int parent = -1;
  Vec3Field offset = {};
  Vec3Field boxmin = {};
  Vec3Field boxmax = {};
  Vec3Field pose = {};
  Mat3Field orient = {};  // turns the box about the pivot (SKEL_FORMAT.md)
  std::array<RangeField, kDofCount> limits = {};  // rotxlimit .. transzlimit
  std::vector<ActivatedDof> activated = {};
};

// A whole parsed file.
struct SkelFile {
  std::string path = {};
  uint64_t source_hash = 0;  // FNV-1a 64 of the bytes parsed (set by parse_skel_file)
  std::vector<JointNode> joints = {};
};

}  // namespace skel
