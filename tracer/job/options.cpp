// Reading and printing the option values the commands and the view share.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <unistd.h>
#include <sstream>

#include "skel/text_lexer.h"
#include "tracer/job/options.h"
#include "tracer/kernel/render.h"

namespace tracer {


int command_error(const char* command, int exit_code, const std::string& message) {
  std::fprintf(stderr, "skelray %s: error: %s\n", command, message.c_str());
  return exit_code;
}

std::string check_threads(int threads) {
  if (threads < 0 || threads > kMaxThreads)
    return "--threads must be between 0 (all cores) and " + std::to_string(kMaxThreads) + ", found " +
           std::to_string(threads);
  return {};
}

std::string parse_view_option(const std::string& name, scene::View& out) {
  if (scene::parse_view(name, out)) return {};
  return "--view expects front, back, left, right, top or three-quarter, found '" + name + "'";
}

std::string joints_summary(const skel::Skeleton& skeleton) {
  return std::to_string(skeleton.joints.size()) + " joints" +
         (skeleton.shape == skel::JointShape::kBones ? ", drawn as bones" : "");
}

bool parse_vec3(const std::string& text, glm::dvec3& out) {
  std::stringstream ss(text);
  std::string part;
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n == 3) return false;
    double v;
    const size_t a = part.find_first_not_of(' '), b = part.find_last_not_of(' ');
    if (a == std::string::npos || skel::parse_number(part.substr(a, b - a + 1), v) != skel::NumberParse::kOk)
      return false;
    out[n++] = v;
  }
  return n == 3 && text.back() != ',';
}

namespace {

constexpr const char* kDofNames[skel::kDofCount] = {"rotx", "roty", "rotz", "transx", "transy", "transz"};

}  // namespace

bool parse_dof_name(const std::string& name, skel::Dof& out) {
  std::string lower = name;
  for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  for (int d = 0; d < skel::kDofCount; ++d) {
    if (lower != kDofNames[d]) continue;
    out = static_cast<skel::Dof>(d);
    return true;
  }
  return false;
}

const char* dof_name(skel::Dof dof) { return kDofNames[dof]; }

int find_joint(const skel::Skeleton& skeleton, const std::string& name) {
  // "#N": the joint at index N in file order (names need not be unique).
  if (name.size() > 1 && name.size() < 12 && name[0] == '#' && name.find_first_not_of("0123456789", 1) == std::string::npos) {
    const long long j = std::stoll(name.substr(1));
    return j < (long long)skeleton.joints.size() ? int(j) : -1;
  }
  for (size_t j = 0; j < skeleton.joints.size(); ++j)
    if (skeleton.joints[j].name == name) return int(j);
  return -1;
}

std::string parse_pose_setting(const std::string& text, const skel::Skeleton& skeleton, PoseSetting& out) {
  const size_t eq = text.rfind('=');
  const size_t dot = eq == std::string::npos ? std::string::npos : text.rfind('.', eq);
  if (dot == std::string::npos || dot == 0)
    return "--pose expects JOINT.DOF=VALUE (DOF: rotx, roty, rotz, transx, transy, transz), found '" + text + "'";
  const std::string name = text.substr(0, dot);
  const std::string dof = text.substr(dot + 1, eq - dot - 1);
  skel::Dof d;
  if (!parse_dof_name(dof, d))
    return "--pose: expected a DOF rotx, roty, rotz, transx, transy or transz after '" + name + ".', found '" + dof + "'";
  double value;
  if (skel::parse_number(text.substr(eq + 1), value) != skel::NumberParse::kOk || !std::isfinite(value))
    return "--pose: expected a finite number after '=', found '" + text.substr(eq + 1) + "'";
  const int j = find_joint(skeleton, name);
  if (j < 0)
    return name[0] == '#' ? "--pose: no joint " + name + " in " + skeleton.source + " (it has " +
                                std::to_string(skeleton.joints.size()) + ")"
                          : "--pose: no joint named '" + name + "' in " + skeleton.source;
  if (!skeleton.joints[size_t(j)].dofs[size_t(d)].active)
    return "--pose: joint '" + name + "' has no free " + dof_name(d) + " (a DOF its type locks)";
  out = {j, d, value};
  return {};
}

std::vector<PoseSetting> pose_edits(const skel::Skeleton& skeleton, const skel::Pose& from, const skel::Pose& to) {
  std::vector<PoseSetting> out;
  for (size_t j = 0; j < skeleton.joints.size(); ++j)
    for (int d = 0; d < skel::kDofCount; ++d)
      if (skeleton.joints[j].dofs[size_t(d)].active && to.dofs[j][size_t(d)] != from.dofs[j][size_t(d)])
        out.push_back({int(j), skel::Dof(d), to.dofs[j][size_t(d)]});
  return out;
}

std::vector<std::string> pose_setting_texts(const skel::Skeleton& skeleton, const std::vector<PoseSetting>& settings) {
  std::map<std::string, int> uses;
  for (const skel::Joint& j : skeleton.joints) ++uses[j.name];
  std::vector<std::string> out;
  for (const PoseSetting& p : settings) {
    // A name another joint shares, or one that reads as an index, is
    // written as the joint's index.
    const std::string& name = skeleton.joints[size_t(p.joint)].name;
    const std::string who = uses[name] == 1 && name.find('=') == std::string::npos && name.rfind('#', 0) != 0
                                ? name
                                : "#" + std::to_string(p.joint);
    char value[40];
    std::snprintf(value, sizeof value, "%.17g", p.value);
    out.push_back(who + "." + kDofNames[p.dof] + "=" + value);
  }
  return out;
}

}  // namespace tracer
