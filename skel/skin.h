// .skin smooth-skinned meshes: the parsed mesh, its fit to a skeleton, linear blend skinning.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "skel/diagnostic.h"
#include "skel/skeleton.h"

namespace skel {

// One attachment of a vertex: a joint index in .skel file order and its weight.
struct SkinInfluence {
  int joint = 0;
  float weight = 0;
};

// A whole .skin file. Per-vertex arrays share one index; the influences of
// vertex v are influences[influence_begin[v] .. influence_begin[v + 1]),
// with weights summing to 1 (the parser normalizes them).
struct SkinMesh {
  std::string path = {};
  uint64_t source_hash = 0;                // FNV-1a 64 of the file's bytes as loaded
  std::vector<glm::dvec3> positions = {};  // bind pose, world space
  std::vector<glm::dvec3> normals = {};    // bind pose, one per vertex
  std::vector<glm::dvec2> texcoords = {};  // empty, or one per vertex
  std::vector<int> influence_begin = {};   // size positions.size() + 1
  std::vector<SkinInfluence> influences = {};
  std::vector<std::array<int, 3>> triangles = {};  // counter-clockwise from outside
  std::vector<glm::dmat4> bindings = {};   // B_j: joint j's world matrix in the bind pose
  SourceLoc bindings_loc = {};             // the 'bindings' keyword (check_skin's errors point at it)
  std::string material_name = {};          // empty if there is no material block
  std::string texture = {};                // resolved against the .skin file's folder; empty if none
  SourceLoc texture_loc = {};              // where the texture was named
};

// Parses .skin text (SKIN_FORMAT.md) without recursion; blocks in any order,
// texcoords and material optional. Unreadable input is one error in `diag`
// (FILE:LINE:COL, what was expected and found) and an empty result: a
// malformed or non-finite number, a block whose count disagrees with what it
// holds (both numbers, at the block's keyword), per-vertex blocks disagreeing
// with `positions`, a triangle index out of range, a joint index below 0 or
// without a binding, a negative weight, a vertex whose weights sum to 0 (an
// error, not a guess: there is no joint it could sensibly follow), a zero
// normal, a binding matrix that cannot be inverted. Counts are never trusted
// for allocation. Warnings: unknown keywords (skipped), a repeated block (the
// last kept), and one warning counting the vertices whose weights did not sum
// to 1 within 1e-4 (every vertex's weights are normalized).
std::optional<SkinMesh> parse_skin(std::string_view text, const std::string& path, Diagnostics& diag);

// Reads and parses a file; with `options.strict` warnings are errors.
std::optional<SkinMesh> load_skin(const std::string& path, const LoadOptions& options, Diagnostics& diag);

// Empty if `mesh` fits `skeleton`, else a message for the first problem:
// bindings not one per joint, a joint index outside the skeleton (naming the
// vertex and the joint), per-vertex arrays of different sizes, a malformed
// influence table, a triangle index out of range.
std::string check_skin(const SkinMesh& mesh, const Skeleton& skeleton);

// The per-joint matrices of one pose: W_j·B_j⁻¹ for points and the inverse
// transpose of its 3×3 part for normals. Joints beyond `world` or the
// bindings have none (their influences are left out).
struct SkinMatrices {
  std::vector<glm::dmat4> point_from_bind;
  std::vector<glm::dmat3> normal_from_bind;
};

// The matrices for joint world matrices `world`, computed once per pose.
// Reuses `out`'s storage, so per-frame calls do not allocate.
void skin_matrices(const SkinMesh& mesh, const std::vector<glm::dmat4>& world, SkinMatrices& out);

// Linear blend skinning (SKIN_FORMAT.md) of vertices [begin, end):
// v' = sum w (W B^-1) v and n' = normalize(sum w (W B^-1)^-T n), written to
// positions[v] and, unless `normals` is null, normals[v] (arrays indexed by
// vertex, at least `end` long). Each vertex reads only the mesh and the
// matrices and writes only its own outputs, so disjoint ranges can run on
// different threads. `mesh` should pass check_skin for the skeleton; a vertex
// left with no usable influence keeps its bind position and normal, and a
// normal that blends to zero stays zero.
void skin_range(const SkinMesh& mesh, const SkinMatrices& m, size_t begin, size_t end, glm::vec3* positions,
                glm::vec3* normals);

// All vertices, on one thread: outputs resized to the vertex count.
void skin_vertices(const SkinMesh& mesh, const std::vector<glm::dmat4>& world, std::vector<glm::vec3>& positions_out,
                   std::vector<glm::vec3>& normals_out);

}  // namespace skel
