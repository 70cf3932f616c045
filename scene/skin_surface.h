// The skinned mesh as an Embree triangle mesh: skinned in parallel, refitted per frame, queried at hits.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "skel/skin.h"

namespace scene {

// Joint weights of one point of the mesh.
struct JointWeight {
  int joint = -1;
  float weight = 0;
};

// The mesh of a .skin file posed on its skeleton. Vertex positions of each
// time step are shared with Embree (no copy); normals are kept per step for
// shading. The SkinMesh must outlive this.
class SkinSurface {
 public:
  SkinSurface(const skel::SkinMesh& mesh, int time_steps);
  SkinSurface(const SkinSurface&) = delete;
  SkinSurface& operator=(const SkinSurface&) = delete;

  // Skins every step's vertices and normals (one pose per step) in parallel.
  void skin(const std::vector<std::vector<glm::dmat4>>& world);

  // A new Embree triangle mesh over the skinned vertices (call skin()
  // first). `refit`: per-frame updates refit the BVH instead of rebuilding it.
  RTCGeometry make_geometry(RTCDevice device, bool refit);

  // Tells Embree the shared vertices changed (after skin()) and re-commits.
  void update_geometry(RTCGeometry geometry);

  const skel::SkinMesh& mesh() const { return *mesh_; }
  int time_steps() const { return int(positions_.size()); }
  size_t vertex_count() const { return mesh_->positions.size(); }
  // Skinned vertices of step `step` (the first vertex_count() entries).
  const std::vector<glm::vec3>& positions(int step) const { return positions_[size_t(step)]; }
  const std::vector<glm::vec3>& normals(int step) const { return normals_[size_t(step)]; }

  // The corners and vertex normals of triangle `prim` at shutter time `time`
  // in [0, 1], interpolated between steps as Embree moves the vertices.
  void triangle_at(unsigned prim, float time, glm::vec3 p[3], glm::vec3 n[3]) const;

  // The shading normal at barycentrics (u, v) of triangle `prim`: the
  // vertex normals interpolated and normalized (the geometric normal's
  // direction `fallback` where they cancel).
  glm::vec3 normal_at(unsigned prim, float u, float v, float time, const glm::vec3& fallback) const;

  // The joint that weighs most at barycentrics (u, v) of `prim`: each
  // corner's weights interpolated by the barycentrics, the largest sum wins
  // (ties to the lower joint index); -1 if no corner has an influence.
  JointWeight dominant_joint(unsigned prim, float u, float v) const;

  // The texture coordinate at (u, v) of `prim`; (0, 0) without texcoords.
  glm::vec2 texcoord_at(unsigned prim, float u, float v) const;

 private:
  const skel::SkinMesh* mesh_;
  std::vector<std::vector<glm::vec3>> positions_;  // per step, one padding entry past the end for Embree
  std::vector<std::vector<glm::vec3>> normals_;    // per step
  skel::SkinMatrices matrices_;
};

}  // namespace scene
