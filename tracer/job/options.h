// Option values the commands and the view share: exit codes, thread counts, views, points, DOFs and poses.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/camera.h"
#include "tracer/kernel/memory_size.h"
#include "skel/pose.h"
#include "skel/skeleton.h"

namespace tracer {

// One DOF set over each sampled pose (`--pose JOINT.DOF=VALUE`, the view's edits).
struct PoseSetting {
  int joint = -1;
  skel::Dof dof = skel::kRotX;
  double value = 0;
};

// Exit codes of the program.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // a write failed, Embree failed
constexpr int kExitBadInput = 2;  // input (file or option) cannot be read
constexpr int kExitInterrupted = 130;  // Ctrl-C (128 + SIGINT), only whole frames written

// Prints "skelray COMMAND: error: MESSAGE" on stderr and returns `exit_code`.
int command_error(const char* command, int exit_code, const std::string& message);

// "N joints", with ", drawn as bones" where the skeleton draws bones: the
// summary lines' count of joints.
std::string joints_summary(const skel::Skeleton& skeleton);

// "" or why `--threads N` is refused: it must be 0 (all cores) to kMaxThreads.
std::string check_threads(int threads);

// `--view NAME` (render and view, one list of names) as a standard view:
// "" or why it is refused.
std::string parse_view_option(const std::string& name, scene::View& out);

// Parses "X,Y,Z" into `out`; false if it is not three finite numbers.
bool parse_vec3(const std::string& text, glm::dvec3& out);

// The DOF named rotx, roty, rotz, transx, transy or transz (any case); false if none.
bool parse_dof_name(const std::string& name, skel::Dof& out);
// Its name as parse_dof_name reads it.
const char* dof_name(skel::Dof dof);

// The joint JOINT names: #N is the joint at index N in file order (names
// need not be unique), anything else the first joint of that name; -1 if none.
int find_joint(const skel::Skeleton& skeleton, const std::string& name);

// Parses "JOINT.DOF=VALUE" against `skeleton`: DOF is rotx, roty, rotz,
// transx, transy or transz (any case), VALUE in the file's units (radians,
// lengths); JOINT is a name (the first joint of that name; it may itself
// hold dots) or #N, the joint at index N in file order. Returns "" or what
// is wrong.
std::string parse_pose_setting(const std::string& text, const skel::Skeleton& skeleton, PoseSetting& out);

// The settings that turn pose `from` of `skeleton` into `to`: one per
// active DOF whose value differs, in joint and DOF order. Both poses must
// fit `skeleton`.
std::vector<PoseSetting> pose_edits(const skel::Skeleton& skeleton, const skel::Pose& from, const skel::Pose& to);

// Settings as --pose reads them, "JOINT.DOF=VALUE" (values printed to
// round-trip exactly), naming a joint by #index where its name is not
// unique or reads as an index.
std::vector<std::string> pose_setting_texts(const skel::Skeleton& skeleton, const std::vector<PoseSetting>& settings);

}  // namespace tracer
