#include "skel/skin.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/mat3x3.hpp>

#include "skel/parser_support.h"

namespace skel {
namespace {

// The keywords of the format, whatever block they belong to: in the wrong
// place they are an error (a missing '}'), never an unknown word.
bool is_format_keyword(std::string_view w) {
  return w == "positions" || w == "normals" || w == "texcoords" || w == "skinweights" || w == "triangles" ||
         w == "bindings" || w == "matrix" || w == "material" || w == "texture";
}

bool is_whole(double v) { return v >= 0 && std::floor(v) == v; }

std::string count_of(size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Where a block was, as written: `'positions 694'` and the keyword's place.
struct BlockInfo {
  bool given = false;
  SourceLoc loc = {};
  std::string label = {};
  std::string count = {};  // as written
};

// The largest index seen in a block, and where, for checks that need a
// count from a block that may come later in the file.
struct MaxIndex {
  long long value = -1;
  SourceLoc loc = {};
  std::string where = {};
};

// The parser proper: a cursor over the tokens. Blocks nest at most two deep
// (bindings/matrix, material), each read by its own loop, so nothing recurses.
class Parser : TokenParser {
 public:
  Parser(const std::vector<Token>& tokens, const std::string& path, Diagnostics& diag)
      : TokenParser(tokens, path, diag, is_format_keyword) {}

  bool read(SkinMesh& mesh) {
    while (true) {
      const Token& t = tokens_[pos_];
      if (t.kind == TokenKind::kEnd) break;
      const bool number = is_number(t);
      const std::string_view w = t.text;
      if (t.kind != TokenKind::kWord || number || w == "matrix" || w == "texture") {
        return fail(t, "expected a block (positions, normals, texcoords, skinweights, triangles, bindings or "
                       "material), found " + std::string(number ? "number " : "") + describe(t) +
                           (w == "matrix" ? " outside a 'bindings' block" : w == "texture" ? " outside a 'material' block" : ""));
      }
      bool ok = true;
      if (w == "positions") ok = read_tuples<3>(positions_, mesh.positions, "vertex", "vertices", kXyz);
      else if (w == "normals") ok = read_tuples<3>(normals_, mesh.normals, "normal", "normals", kXyz);
      else if (w == "texcoords") ok = read_tuples<2>(texcoords_, mesh.texcoords, "texture coordinate", "texture coordinates", kUv);
      else if (w == "skinweights") ok = read_weights(mesh);
      else if (w == "triangles") ok = read_triangles(mesh);
      else if (w == "bindings") ok = read_bindings(mesh);
      else if (w == "material") ok = read_material(mesh);
      else ok = skip_unknown();
      if (!ok) return false;
    }
    if (!check_whole_file(mesh)) return false;
    mesh.bindings_loc = bindings_.loc;
    return true;
  }

 private:
  static constexpr const char* kXyz[] = {"x", "y", "z"};
  static constexpr const char* kUv[] = {"u", "v"};

  // An index token (a triangle's vertex, an attachment's joint): a whole number in [0, INT_MAX].
  bool read_index(const Token& t, int& out, const std::string& what) {
    double v;
    if (!read_number(t, v, what)) return false;
    if (v < 0) return fail(t, "expected " + what + " >= 0, found " + describe(t));
    if (!is_whole(v)) return fail(t, "expected a whole number as " + what + ", found " + describe(t));
    if (v > INT_MAX) return fail(t, "expected " + what + " below 2147483648, found " + describe(t));
    out = static_cast<int>(v);
    return true;
  }

  // `KEYWORD COUNT {` at pos_: consumes the three tokens and records the
  // block (warning if it came before). COUNT is checked later against
  // what the block holds, never used to size anything.
  bool open_block(BlockInfo& info, double& declared) {
    const Token& key = tokens_[pos_];
    const Token& count = tokens_[pos_ + 1];
    const std::string what = "the count after '" + std::string(key.text) + "'";
    if (!read_number(count, declared, what)) return false;
    if (!is_whole(declared)) return fail(count, "expected a whole number >= 0 as " + what + ", found " + describe(count));
    if (!expect_open_brace(2, key.text, count.text)) return false;
    if (info.given) {
      warn(key.loc, "'" + std::string(key.text) + "' block given twice (first at " + loc_text(info.loc) +
                        "); keeping the last");
    }
    const std::string label = "'" + std::string(key.text) + " " + std::string(count.text) + "'";
    info = {true, key.loc, label, std::string(count.text)};
    return true;
  }

  // At an item boundary inside `info`'s block: true (and pos_ past it) if
  // the block closes here; false with `error` set if the token cannot start
  // an item of `item`; otherwise false and the item is read by the caller.
  bool at_close(const BlockInfo& info, size_t read, const char* one, const char* many, const std::string& item,
                bool& error) {
    const Token& t = tokens_[pos_];
    error = false;
    if (t.kind == TokenKind::kCloseBrace) {
      ++pos_;
      return true;
    }
    error = true;
    if (t.kind == TokenKind::kEnd) {
      return fail(t, "expected '}' to close the " + info.label + " block opened at " + loc_text(info.loc) + " (" +
                         count_of(read, one, many) + " read), found end of file");
    }
    if (t.kind == TokenKind::kWord && is_format_keyword(t.text)) {
      return fail(t, "expected " + item + " or '}', found " + describe(t) + " inside the " + info.label +
                         " block opened at " + loc_text(info.loc) + " (missing '}'?)");
    }
    if (t.kind == TokenKind::kOpenBrace) return fail(t, "expected " + item + " or '}', found '{'");
    error = false;
    return false;
  }

  // After a block closed holding `read` items: an error at the block unless
  // it held what it declared.
  bool check_count(const BlockInfo& info, double declared, size_t read, const char* one, const char* many) {
    if (static_cast<double>(read) == declared) return true;
    return fail(info.loc, "the " + info.label + " block holds " + count_of(read, one, many) + ", not " + info.count);
  }

  // `positions N { x y z ... }`, `normals`, `texcoords`: D numbers per item.
  template <int D>
  bool read_tuples(BlockInfo& info, std::vector<glm::vec<D, double>>& out, const char* one, const char* many,
                   const char* const* component) {
    double declared;
    if (!open_block(info, declared)) return false;
    const bool normal = std::string_view(one) == "normal";
    std::vector<glm::vec<D, double>> items;
    std::string item = std::string("a ") + one + " (" + component[0];
    for (int c = 1; c < D; ++c) item += std::string(" ") + component[c];
    item += ")";
    while (true) {
      bool error;
      if (at_close(info, items.size(), one, many, item, error)) break;
      if (error) return false;
      glm::vec<D, double> v;
      const std::string which = std::string(one) + " " + std::to_string(items.size());
      for (int c = 0; c < D; ++c) {
        if (!read_number(tokens_[pos_ + c], v[c], "the " + std::string(component[c]) + " of " + which)) return false;
      }
      if (normal && v == glm::vec<D, double>(0)) {
        return fail(tokens_[pos_], "expected a non-zero normal as " + which + ", found 0 0 0");
      }
      items.push_back(v);
      pos_ += D;
    }
    if (!check_count(info, declared, items.size(), one, many)) return false;
    out = std::move(items);
    return true;
  }

  // `skinweights N { K joint weight ... }`. Every vertex's weights are
  // normalized; one warning counts those that were off by more than 1e-4.
  bool read_weights(SkinMesh& mesh) {
    double declared;
    if (!open_block(weights_, declared)) return false;
    std::vector<int> begin{0};
    std::vector<SkinInfluence> influences;
    MaxIndex max_joint;
    size_t off = 0;
    const std::string item = "a vertex's attachments (K, then K pairs of joint and weight)";
    while (true) {
      bool error;
      if (at_close(weights_, begin.size() - 1, "vertex", "vertices", item, error)) break;
      if (error) return false;
      const size_t v = begin.size() - 1;
      const std::string which = "vertex " + std::to_string(v);
      const Token& k_token = tokens_[pos_];
      double k;
      if (!read_number(k_token, k, "the number of attachments of " + which)) return false;
      if (!is_whole(k)) {
        return fail(k_token, "expected a whole number >= 0 as the number of attachments of " + which + ", found " +
                                 describe(k_token));
      }
      ++pos_;
      double sum = 0;
      const size_t first = influences.size();
      for (double a = 0; a < k; ++a) {
        const std::string attachment = "attachment " + std::to_string(static_cast<long long>(a)) + " of " + which;
        const Token& joint_token = tokens_[pos_];
        int joint;
        if (!read_index(joint_token, joint, "the joint index of " + attachment)) return false;
        const Token& weight_token = tokens_[pos_ + 1];
        double weight;
        if (!read_number(weight_token, weight, "the weight of " + attachment)) return false;
        if (weight < 0) {
          return fail(weight_token, "expected a weight >= 0 as the weight of " + attachment + ", found " +
                                        describe(weight_token));
        }
        if (joint > max_joint.value) max_joint = {joint, joint_token.loc, attachment};
        influences.push_back({joint, static_cast<float>(weight)});
        sum += weight;
        pos_ += 2;
      }
      if (!(sum > 0)) {
        return fail(k_token, "expected weights that sum to 1 for " + which + ", found " +
                                 (k == 0 ? std::string("no attachments") : std::string("weights that sum to 0")) +
                                 " (a vertex must follow at least one joint)");
      }
      if (std::fabs(sum - 1) > 1e-4) ++off;
      for (size_t i = first; i < influences.size(); ++i) {
        influences[i].weight = static_cast<float>(influences[i].weight / sum);
      }
      if (influences.size() > INT_MAX) return fail(k_token, "expected at most 2147483647 attachments in all");
      begin.push_back(static_cast<int>(influences.size()));
    }
    if (!check_count(weights_, declared, begin.size() - 1, "vertex", "vertices")) return false;
    if (off > 0) {
      warn(weights_.loc, "the weights of " + count_of(off, "vertex", "vertices") +
                             " do not sum to 1 (within 1e-4); normalized them");
    }
    mesh.influence_begin = std::move(begin);
    mesh.influences = std::move(influences);
    max_joint_ = max_joint;
    return true;
  }

  // `triangles M { i j k ... }`.
  bool read_triangles(SkinMesh& mesh) {
    double declared;
    if (!open_block(triangles_, declared)) return false;
    std::vector<std::array<int, 3>> triangles;
    MaxIndex max_vertex;
    while (true) {
      bool error;
      if (at_close(triangles_, triangles.size(), "triangle", "triangles", "a triangle (i j k)", error)) break;
      if (error) return false;
      const std::string which = "triangle " + std::to_string(triangles.size());
      static const char* kCorner[] = {"first", "second", "third"};
      std::array<int, 3> tri;
      for (int c = 0; c < 3; ++c) {
        const Token& t = tokens_[pos_ + c];
        if (!read_index(t, tri[c], "the " + std::string(kCorner[c]) + " vertex index of " + which)) return false;
        if (tri[c] > max_vertex.value) max_vertex = {tri[c], t.loc, which};
      }
      triangles.push_back(tri);
      pos_ += 3;
    }
    if (!check_count(triangles_, declared, triangles.size(), "triangle", "triangles")) return false;
    mesh.triangles = std::move(triangles);
    max_vertex_ = max_vertex;
    return true;
  }

  // `bindings J { matrix { a b c d } ... }`: rows a, b, c, d are the columns of B.
  bool read_bindings(SkinMesh& mesh) {
    double declared;
    if (!open_block(bindings_, declared)) return false;
    std::vector<glm::dmat4> bindings;
    const std::string item = "'matrix {'";
    while (true) {
      const Token& t = tokens_[pos_];
      const bool is_matrix = t.kind == TokenKind::kWord && t.text == "matrix";
      bool error = false;
      if (!is_matrix && at_close(bindings_, bindings.size(), "matrix", "matrices", item, error)) break;
      if (error) return false;
      if (!is_matrix) {
        if (!skip_unknown_or_fail(item + " or '}'", "too many numbers in the previous matrix?")) return false;
        continue;
      }
      const std::string which = "matrix " + std::to_string(bindings.size());
      if (!expect_open_brace(1, "matrix")) return false;
      glm::dmat4 b(1.0);
      static const char* kRow[] = {"a (x axis)", "b (y axis)", "c (z axis)", "d (origin)"};
      for (int i = 0; i < 12; ++i) {
        const std::string what = "number " + std::to_string(i % 3 + 1) + " of row " + kRow[i / 3] + " of " + which;
        if (!read_number(tokens_[pos_ + i], b[i / 3][i % 3], what)) return false;
      }
      pos_ += 12;
      const Token& close = tokens_[pos_];
      if (close.kind != TokenKind::kCloseBrace) {
        return fail(close, "expected '}' after the 12 numbers of " + which + " opened at " + loc_text(t.loc) +
                               ", found " + describe(close));
      }
      ++pos_;
      const double det = glm::determinant(b);
      if (!(std::fabs(det) > 1e-12)) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.3g", det);
        return fail(t, "expected an invertible bind matrix as " + which + ", found one with determinant " + buf);
      }
      bindings.push_back(b);
    }
    if (!check_count(bindings_, declared, bindings.size(), "matrix", "matrices")) return false;
    mesh.bindings = std::move(bindings);
    return true;
  }

  // `material NAME { texture FILE }`, FILE resolved against the .skin file's folder.
  bool read_material(SkinMesh& mesh) {
    const Token& key = tokens_[pos_];
    const Token& name = tokens_[pos_ + 1];
    if (name.kind != TokenKind::kWord) return fail(name, "expected a material name after 'material', found " + describe(name));
    if (!expect_open_brace(2, "material", name.text)) return false;
    const std::string label = "'material " + std::string(name.text) + "'";
    if (material_.given) {
      warn(key.loc, "'material' block given twice (first at " + loc_text(material_.loc) + "); keeping the last");
    }
    material_ = {true, key.loc, label, {}};
    std::string texture;
    SourceLoc texture_loc;
    while (true) {
      const Token& t = tokens_[pos_];
      if (t.kind == TokenKind::kCloseBrace) {
        ++pos_;
        break;
      }
      if (t.kind == TokenKind::kEnd) {
        return fail(t, "expected '}' to close the " + label + " block opened at " + loc_text(key.loc) +
                           ", found end of file");
      }
      if (t.kind == TokenKind::kOpenBrace || is_number(t) ||
          (is_format_keyword(t.text) && t.text != "texture")) {
        return fail(t, "expected 'texture' or '}' in the " + label + " block opened at " + loc_text(key.loc) +
                           ", found " + describe(t) + (t.kind == TokenKind::kWord && is_format_keyword(t.text) ? " (missing '}'?)" : ""));
      }
      if (t.text != "texture") {
        if (!skip_unknown()) return false;
        continue;
      }
      const Token& file = tokens_[pos_ + 1];
      if (file.kind != TokenKind::kWord) return fail(file, "expected a file name after 'texture', found " + describe(file));
      if (!texture.empty()) {
        warn(t.loc, "'texture' given twice in one material (first at " + loc_text(texture_loc) +
                      "); keeping the last");
      }
      texture = std::string(file.text);
      texture_loc = t.loc;
      pos_ += 2;
    }
    mesh.material_name = std::string(name.text);
    mesh.texture.clear();
    if (!texture.empty()) {
      const std::filesystem::path file(texture);
      mesh.texture = file.is_absolute() ? file.string() : (std::filesystem::path(path_).parent_path() / file).string();
      mesh.texture_loc = texture_loc;
    }
    return true;
  }

  // The checks that need every block: required blocks present, per-vertex
  // blocks matching `positions`, indices within the counts of other blocks.
  bool check_whole_file(const SkinMesh& mesh) {
    const Token& end = tokens_[pos_];
    struct Required { const BlockInfo& info; const char* name; };
    for (const Required& r : {Required{positions_, "positions"}, Required{normals_, "normals"},
                              Required{weights_, "skinweights"}, Required{triangles_, "triangles"},
                              Required{bindings_, "bindings"}}) {
      if (!r.info.given) {
        return fail(end, std::string("expected a '") + r.name + " N { ... }' block, found end of file without one");
      }
    }
    const size_t n = mesh.positions.size();
    if (n > INT_MAX) return fail(positions_.loc, "expected at most 2147483647 vertices");
    struct PerVertex { const BlockInfo& info; size_t count; const char* one; const char* many; };
    for (const PerVertex& b : {PerVertex{normals_, mesh.normals.size(), "normal", "normals"},
                               PerVertex{texcoords_, mesh.texcoords.size(), "texture coordinate", "texture coordinates"},
                               PerVertex{weights_, mesh.influence_begin.size() - 1, "vertex", "vertices"}}) {
      if (b.info.given && b.count != n) {
        return fail(b.info.loc, "the " + b.info.label + " block holds " + count_of(b.count, b.one, b.many) +
                                    " but the " + positions_.label + " block at " + loc_text(positions_.loc) +
                                    " holds " + count_of(n, "vertex", "vertices") + ": expected one per vertex");
      }
    }
    if (max_vertex_.value >= static_cast<long long>(n)) {
      return fail(max_vertex_.loc, "expected a vertex index below " + std::to_string(n) + " (the " +
                                       positions_.label + " block at " + loc_text(positions_.loc) + ") in " +
                                       max_vertex_.where + ", found " + std::to_string(max_vertex_.value));
    }
    if (max_joint_.value >= static_cast<long long>(mesh.bindings.size())) {
      return fail(max_joint_.loc, "expected a joint index below " + std::to_string(mesh.bindings.size()) +
                                      " (the " + bindings_.label + " block at " + loc_text(bindings_.loc) +
                                      ") in " + max_joint_.where + ", found " + std::to_string(max_joint_.value));
    }
    return true;
  }

  BlockInfo positions_, normals_, texcoords_, weights_, triangles_, bindings_, material_;
  MaxIndex max_vertex_, max_joint_;
};

}  // namespace

std::optional<SkinMesh> parse_skin(std::string_view text, const std::string& path, Diagnostics& diag) {
  return parse_tokens<Parser, SkinMesh>(text, path, FileKind::kSkin, diag);
}

std::optional<SkinMesh> load_skin(const std::string& path, const LoadOptions& options, Diagnostics& diag) {
  return load_text_file(path, options.strict, diag, parse_skin);
}

std::string check_skin(const SkinMesh& mesh, const Skeleton& skeleton) {
  const size_t joints = skeleton.joints.size();
  const size_t n = mesh.positions.size();
  const std::string skel_name = "skeleton '" + skeleton.source + "'";
  if (mesh.bindings.size() != joints) {
    return "expected one binding per joint of " + skel_name + " (" + count_of(joints, "joint", "joints") +
           "), found " + count_of(mesh.bindings.size(), "binding", "bindings") + " in skin '" + mesh.path + "'";
  }
  if (mesh.normals.size() != n) {
    return "skin '" + mesh.path + "' has " + count_of(n, "vertex", "vertices") + " but " +
           count_of(mesh.normals.size(), "normal", "normals");
  }
  if (!mesh.texcoords.empty() && mesh.texcoords.size() != n) {
    return "skin '" + mesh.path + "' has " + count_of(n, "vertex", "vertices") + " but " +
           count_of(mesh.texcoords.size(), "texture coordinate", "texture coordinates");
  }
  if (mesh.influence_begin.size() != n + 1) {
    return "skin '" + mesh.path + "' has " + count_of(n, "vertex", "vertices") + " but skin weights for " +
           count_of(mesh.influence_begin.empty() ? 0 : mesh.influence_begin.size() - 1, "vertex", "vertices");
  }
  if (mesh.influence_begin[0] != 0 || static_cast<size_t>(mesh.influence_begin[n]) != mesh.influences.size()) {
    return "skin '" + mesh.path + "': influence table does not span the " +
           count_of(mesh.influences.size(), "influence", "influences");
  }
  for (size_t v = 0; v < n; ++v) {
    if (mesh.influence_begin[v + 1] < mesh.influence_begin[v]) {
      return "skin '" + mesh.path + "': influence table decreases at vertex " + std::to_string(v);
    }
    for (int i = mesh.influence_begin[v]; i < mesh.influence_begin[v + 1]; ++i) {
      const int j = mesh.influences[static_cast<size_t>(i)].joint;
      if (j < 0 || static_cast<size_t>(j) >= joints) {
        return "skin '" + mesh.path + "': vertex " + std::to_string(v) + " is bound to joint " + std::to_string(j) +
               ", beyond " + skel_name + " with " + count_of(joints, "joint", "joints") +
               (joints > 0 ? " (0.." + std::to_string(joints - 1) + ")" : "");
      }
    }
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int i : mesh.triangles[t]) {
      if (i < 0 || static_cast<size_t>(i) >= n) {
        return "skin '" + mesh.path + "': triangle " + std::to_string(t) + " uses vertex " + std::to_string(i) +
               ", beyond its " + count_of(n, "vertex", "vertices");
      }
    }
  }
  return {};
}

void skin_matrices(const SkinMesh& mesh, const std::vector<glm::dmat4>& world, SkinMatrices& out) {
  const size_t joints = std::min(world.size(), mesh.bindings.size());
  out.point_from_bind.resize(joints);
  out.normal_from_bind.resize(joints);
  for (size_t j = 0; j < joints; ++j) {
    out.point_from_bind[j] = world[j] * glm::inverse(mesh.bindings[j]);
    // Translation does not move directions: the 3×3 part is enough.
    out.normal_from_bind[j] = glm::inverseTranspose(glm::dmat3(out.point_from_bind[j]));
  }
}

void skin_range(const SkinMesh& mesh, const SkinMatrices& m, size_t begin, size_t end, glm::vec3* positions,
                glm::vec3* normals) {
  const size_t n = mesh.positions.size();
  const size_t joints = m.point_from_bind.size();
  const bool has_table = mesh.influence_begin.size() == n + 1;
  end = std::min(end, n);
  for (size_t v = begin; v < end; ++v) {
    const glm::dvec4 p(mesh.positions[v], 1.0);
    const glm::dvec3 nrm = v < mesh.normals.size() ? mesh.normals[v] : glm::dvec3(0.0);
    glm::dvec3 p_sum(0.0), n_sum(0.0);
    double used = 0;
    if (has_table) {
      for (int i = mesh.influence_begin[v]; i < mesh.influence_begin[v + 1]; ++i) {
        const SkinInfluence& inf = mesh.influences[static_cast<size_t>(i)];
        if (inf.joint < 0 || static_cast<size_t>(inf.joint) >= joints) continue;
        const double w = inf.weight;
        const glm::dmat4& a = m.point_from_bind[size_t(inf.joint)];
        p_sum += w * (glm::dvec3(a[0]) * p.x + glm::dvec3(a[1]) * p.y + glm::dvec3(a[2]) * p.z + glm::dvec3(a[3]));
        if (normals) n_sum += w * (m.normal_from_bind[size_t(inf.joint)] * nrm);
        used += w;
      }
    }
    if (!(used > 0)) {  // nothing to follow: stay in the bind pose
      p_sum = mesh.positions[v];
      n_sum = nrm;
    }
    positions[v] = glm::vec3(p_sum);
    if (normals) {
      const double len = glm::length(n_sum);
      normals[v] = len > 0 ? glm::vec3(n_sum / len) : glm::vec3(0.0f);
    }
  }
}

void skin_vertices(const SkinMesh& mesh, const std::vector<glm::dmat4>& world, std::vector<glm::vec3>& positions_out,
                   std::vector<glm::vec3>& normals_out) {
  SkinMatrices m;
  skin_matrices(mesh, world, m);
  positions_out.resize(mesh.positions.size());
  normals_out.resize(mesh.positions.size());
  skin_range(mesh, m, 0, mesh.positions.size(), positions_out.data(), normals_out.data());
}

}  // namespace skel
