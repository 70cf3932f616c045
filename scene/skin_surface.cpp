#include "scene/skin_surface.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>

#include "scene/parallel.h"

namespace scene {
namespace {

// Vertices per parallel task: large enough that scheduling costs little
// next to ~40 ns of skinning per vertex.
constexpr size_t kSkinGrain = 4096;

}  // namespace

SkinSurface::SkinSurface(const skel::SkinMesh& mesh, int time_steps) : mesh_(&mesh) {
  const size_t n = mesh.positions.size();
  positions_.assign(size_t(std::max(1, time_steps)), std::vector<glm::vec3>(n + 1, glm::vec3(0)));
  normals_.assign(positions_.size(), std::vector<glm::vec3>(n, glm::vec3(0)));
}

void SkinSurface::skin(const std::vector<std::vector<glm::dmat4>>& world) {
  const size_t n = mesh_->positions.size();
  for (size_t step = 0; step < positions_.size(); ++step) {
    skel::skin_matrices(*mesh_, world[std::min(step, world.size() - 1)], matrices_);
    glm::vec3* p = positions_[step].data();
    glm::vec3* nrm = normals_[step].data();
    scene::parallel_for(tbb::blocked_range<size_t>(0, n, kSkinGrain), [&](const tbb::blocked_range<size_t>& r) {
      skel::skin_range(*mesh_, matrices_, r.begin(), r.end(), p, nrm);
    });
  }
}

RTCGeometry SkinSurface::make_geometry(RTCDevice device, bool refit) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryTimeStepCount(g, unsigned(positions_.size()));
  const size_t n = mesh_->positions.size();
  for (size_t step = 0; step < positions_.size(); ++step) {
    // Shared, not copied: skin() writes straight into what Embree reads.
    // The extra entry past the end is the padding Embree's 16-byte loads need.
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, unsigned(step), RTC_FORMAT_FLOAT3, positions_[step].data(),
                               0, sizeof(glm::vec3), n);
  }
  const auto& tris = mesh_->triangles;
  auto* idx = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), tris.size()));
  for (size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) idx[3 * t + size_t(k)] = unsigned(tris[t][size_t(k)]);
  if (refit) rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_REFIT);
  rtcCommitGeometry(g);
  return g;
}

void SkinSurface::update_geometry(RTCGeometry g) {
  for (size_t step = 0; step < positions_.size(); ++step)
    rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, unsigned(step));
  rtcCommitGeometry(g);
}

void SkinSurface::triangle_at(unsigned prim, float time, glm::vec3 p[3], glm::vec3 n[3]) const {
  const std::array<int, 3>& tri = mesh_->triangles[prim];
  const int steps = int(positions_.size());
  if (steps == 1) {
    for (int k = 0; k < 3; ++k) {
      p[k] = positions_[0][size_t(tri[size_t(k)])];
      n[k] = normals_[0][size_t(tri[size_t(k)])];
    }
    return;
  }
  // Embree's motion blur: linear between neighbouring steps.
  const float f = std::clamp(time, 0.0f, 1.0f) * float(steps - 1);
  const int s0 = std::min(int(f), steps - 2);
  const float w = f - float(s0);
  for (int k = 0; k < 3; ++k) {
    const size_t v = size_t(tri[size_t(k)]);
    p[k] = positions_[size_t(s0)][v] * (1.0f - w) + positions_[size_t(s0) + 1][v] * w;
    n[k] = normals_[size_t(s0)][v] * (1.0f - w) + normals_[size_t(s0) + 1][v] * w;
  }
}

glm::vec3 SkinSurface::normal_at(unsigned prim, float u, float v, float time, const glm::vec3& fallback) const {
  glm::vec3 p[3], n[3];
  triangle_at(prim, time, p, n);
  const glm::vec3 s = n[0] * (1.0f - u - v) + n[1] * u + n[2] * v;
  const float len = glm::length(s);
  return len > 1e-12f ? s / len : fallback;
}

JointWeight SkinSurface::dominant_joint(unsigned prim, float u, float v) const {
  const std::array<int, 3>& tri = mesh_->triangles[prim];
  const float bary[3] = {1.0f - u - v, u, v};
  // A few influences per corner: a small linear table beats a map.
  constexpr int kMax = 48;
  JointWeight sums[kMax];
  int count = 0;
  for (int k = 0; k < 3; ++k) {
    const size_t vert = size_t(tri[size_t(k)]);
    for (int i = mesh_->influence_begin[vert]; i < mesh_->influence_begin[vert + 1]; ++i) {
      const skel::SkinInfluence& inf = mesh_->influences[size_t(i)];
      const float w = inf.weight * bary[k];
      int slot = 0;
      while (slot < count && sums[slot].joint != inf.joint) ++slot;
      if (slot == count) {
        if (count == kMax) continue;  // more than 48 joints on one triangle: the rest are too light to win
        sums[count++] = {inf.joint, 0.0f};
      }
      sums[slot].weight += w;
    }
  }
  JointWeight best;
  for (int s = 0; s < count; ++s) {
    if (best.joint < 0 || sums[s].weight > best.weight ||
        (sums[s].weight == best.weight && sums[s].joint < best.joint))
      best = sums[s];
  }
  return best;
}

glm::vec2 SkinSurface::texcoord_at(unsigned prim, float u, float v) const {
  if (mesh_->texcoords.empty()) return glm::vec2(0);
  const std::array<int, 3>& tri = mesh_->triangles[prim];
  const glm::dvec2 t = mesh_->texcoords[size_t(tri[0])] * double(1.0f - u - v) +
                       mesh_->texcoords[size_t(tri[1])] * double(u) + mesh_->texcoords[size_t(tri[2])] * double(v);
  return glm::vec2(t);
}

}  // namespace scene
