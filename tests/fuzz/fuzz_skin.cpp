// libFuzzer harness: .skin text -> parse_skin -> check_skin against a
// skeleton of as many joints as the mesh has bindings -> skinning in the
// bind pose (where every vertex must stay put) and in a moved pose.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "skel/skin.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > skelray_fuzz::kMaxInput) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  skel::Diagnostics diag;
  std::optional<skel::SkinMesh> mesh = skel::parse_skin(text, "fuzz.skin", diag);
  FUZZ_CHECK(mesh.has_value() == diag.ok(), "parse_skin: result and diagnostics disagree");
  FUZZ_CHECK(diag.warnings.size() <= skel::Diagnostics::kMaxWarnings, "more warnings kept than kMaxWarnings");
  for (const skel::Diagnostic& d : diag.warnings) (void)skel::format_diagnostic(d);
  for (const skel::Diagnostic& d : diag.errors) (void)skel::format_diagnostic(d);
  if (!mesh) return 0;
  const size_t n = mesh->positions.size();
  // Bound the work per input: skinning cost is joints x vertices.
  if (mesh->bindings.size() > 4096 || n > 1u << 16) return 0;

  skel::Skeleton skeleton;
  skeleton.source = "fuzz.skel";
  skeleton.joints.resize(mesh->bindings.size());
  const std::string why = skel::check_skin(*mesh, skeleton);
  FUZZ_CHECK(why.empty(), "a parsed mesh fits a skeleton with one joint per binding: " + why);
  for (size_t v = 0; v < n; ++v) {
    double sum = 0;
    for (int i = mesh->influence_begin[v]; i < mesh->influence_begin[v + 1]; ++i)
      sum += mesh->influences[size_t(i)].weight;
    FUZZ_CHECK(std::abs(sum - 1.0) < 1e-3, "weights of vertex " + std::to_string(v) + " normalized, sum " + std::to_string(sum));
  }

  std::vector<glm::vec3> p, nrm;
  skel::skin_vertices(*mesh, mesh->bindings, p, nrm);
  FUZZ_CHECK(p.size() == n && nrm.size() == n, "one output per vertex");
  // In the bind pose W B^-1 is the identity up to rounding, and with rigid
  // bindings (rotation and translation, the usual case) that rounding is
  // small: every vertex stays put.
  bool rigid = true;
  for (const glm::dmat4& b : mesh->bindings) {
    const glm::dmat3 r(b);
    const glm::dmat3 e = glm::transpose(r) * r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rigid &= std::abs(e[i][j] - (i == j ? 1.0 : 0.0)) < 1e-9;
    rigid &= glm::length(glm::dvec3(b[3])) < 1e6;
  }
  for (size_t v = 0; v < n && rigid; ++v) {
    const glm::dvec3 want = mesh->positions[v];
    const double scale = 1.0 + glm::length(want);
    if (scale < 1e6)
      FUZZ_CHECK(glm::length(glm::dvec3(p[v]) - want) < 1e-4 * scale,
                 "vertex " + std::to_string(v) + " moved in the bind pose");
  }
  std::vector<glm::dmat4> moved(mesh->bindings.size(), glm::dmat4(1.0));
  skel::skin_vertices(*mesh, moved, p, nrm);
  std::vector<glm::dmat4> too_few(mesh->bindings.size() / 2, glm::dmat4(1.0));
  skel::skin_vertices(*mesh, too_few, p, nrm);  // influences beyond `world` are left out, not read
  return 0;
}
