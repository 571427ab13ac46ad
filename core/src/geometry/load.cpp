// load_mesh: read any format assimp knows, flatten the node tree into world
// space, apply the scene transform, weld.
#include "geometry/mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <system_error>
#include <utility>

namespace fountain::geometry {
namespace {

// Everything but positions and faces: with normals or UVs left in,
// JoinIdenticalVertices keeps copies of a corner that differ only in those.
constexpr int kDroppedComponents = aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
                                   aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
                                   aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS |
                                   aiComponent_MATERIALS;

void check_file(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) throw GeometryError(path + ": mesh file not found");
    if (!fs::is_regular_file(st)) throw GeometryError(path + ": not a regular file");
    const auto size = fs::file_size(path, ec);
    if (ec) throw GeometryError(path + ": cannot read the file size (" + ec.message() + ")");
    if (size == 0) throw GeometryError(path + ": mesh file is empty");
}

// A PLY header declares its element counts; the importer reserves memory for
// them before reading a byte of data. Each vertex and face takes at least one
// byte, so a count beyond the file's size is a damaged or hostile header.
void check_ply_counts(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return;  // not PLY: the importer decides
    const auto size = std::filesystem::file_size(path);
    for (int n = 0; n < 10000 && std::getline(in, line); ++n) {
        if (line.rfind("end_header", 0) == 0) return;
        std::istringstream words(line);
        std::string keyword, element, count;
        words >> keyword >> element >> count;
        if (keyword != "element") continue;
        errno = 0;
        const unsigned long long v = std::strtoull(count.c_str(), nullptr, 10);
        if (errno == ERANGE || v > size)
            throw GeometryError(path + ": the PLY header declares " + count + " " + element +
                                " elements, more than the file's " + std::to_string(size) +
                                " bytes can hold (a damaged header?)");
    }
}

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
    Eigen::Matrix4d e;
    for (unsigned r = 0; r < 4; ++r)
        for (unsigned c = 0; c < 4; ++c) e(r, c) = m[r][c];
    return e;
}

// Triangles of every mesh instance in the node tree, in world space.
struct Soup {
    std::vector<double> vertices;
    std::vector<uint32_t> triangles;
    size_t other_primitives = 0;  // points and lines: not surfaces
};

void append_instance(const std::string& path, const aiMesh& mesh, const Eigen::Matrix4d& world,
                     const Transform& transform, Soup& soup) {
    const Eigen::Matrix3d scene_linear = transform.linear();
    // A mirroring placement turns the winding inside out; undo that so the
    // normals stay on the side the file meant.
    const bool flip = (scene_linear * world.topLeftCorner<3, 3>()).determinant() < 0;
    const size_t base = soup.vertices.size() / 3;
    if (base + mesh.mNumVertices >= FTN_NONE) throw GeometryError(path + ": too many vertices");
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
        const aiVector3D& v = mesh.mVertices[i];
        const Eigen::Vector3d local(v.x, v.y, v.z);
        if (!local.allFinite())
            throw GeometryError(path + ": vertex " + std::to_string(i) + " of mesh '" + mesh.mName.C_Str() +
                                "' is not finite (NaN or infinity)");
        const Eigen::Vector3d p = transform.apply((world * local.homogeneous()).head<3>());
        if (!p.allFinite())
            throw GeometryError(path + ": vertex " + std::to_string(i) + " of mesh '" + mesh.mName.C_Str() +
                                "' is not finite after the node and scene transforms");
        soup.vertices.insert(soup.vertices.end(), {p.x(), p.y(), p.z()});
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace& face = mesh.mFaces[f];
        if (face.mNumIndices != 3) {
            ++soup.other_primitives;
            continue;
        }
        uint32_t idx[3];
        for (int k = 0; k < 3; ++k) {
            if (face.mIndices[k] >= mesh.mNumVertices)
                throw GeometryError(path + ": face " + std::to_string(f) + " of mesh '" + mesh.mName.C_Str() +
                                    "' refers to a missing vertex");
            idx[k] = static_cast<uint32_t>(base + face.mIndices[k]);
        }
        if (flip) std::swap(idx[1], idx[2]);
        soup.triangles.insert(soup.triangles.end(), idx, idx + 3);
    }
}

}  // namespace

Mesh load_mesh(const std::string& name, const std::string& path, const Transform& transform, double tolerance) {
    check_file(path);
    check_ply_counts(path);
    if (!transform.translate.allFinite() || !transform.rotate_deg.allFinite() || !transform.scale.allFinite())
        throw GeometryError(path + ": the scene transform of '" + name + "' is not finite");
    if (transform.scale.prod() == 0.0)
        throw GeometryError(path + ": the scene transform of '" + name + "' has a zero scale");

    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, kDroppedComponents);
    const aiScene* scene = nullptr;
    try {
        scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_RemoveComponent |
                                            aiProcess_JoinIdenticalVertices | aiProcess_ValidateDataStructure);
    } catch (const std::bad_alloc&) {
        throw GeometryError(path + ": not enough memory to read the mesh (does its header declare too many elements?)");
    }
    if (!scene) throw GeometryError(path + ": not a readable mesh file (" + importer.GetErrorString() + ")");
    if (!scene->mRootNode || scene->mNumMeshes == 0) throw GeometryError(path + ": file contains no mesh");

    // Walk the node tree with an explicit stack, composing node transforms.
    Soup soup;
    std::vector<std::pair<const aiNode*, Eigen::Matrix4d>> stack = {
        {scene->mRootNode, to_eigen(scene->mRootNode->mTransformation)}};
    while (!stack.empty()) {
        auto [node, world] = stack.back();
        stack.pop_back();
        for (unsigned i = 0; i < node->mNumMeshes; ++i) {
            if (node->mMeshes[i] >= scene->mNumMeshes) throw GeometryError(path + ": node refers to a missing mesh");
            append_instance(path, *scene->mMeshes[node->mMeshes[i]], world, transform, soup);
        }
        for (unsigned c = node->mNumChildren; c-- > 0;)
            stack.emplace_back(node->mChildren[c], world * to_eigen(node->mChildren[c]->mTransformation));
    }
    if (soup.triangles.empty())
        throw GeometryError(path + ": file contains no triangles" +
                            (soup.other_primitives ? " (only " + std::to_string(soup.other_primitives) +
                                                         " points or lines)"
                                                   : std::string()));

    Mesh mesh;
    try {
        mesh = build_mesh(name, soup.vertices, soup.triangles, tolerance);
    } catch (const GeometryError& e) {
        throw GeometryError(path + ": " + e.what());
    }
    mesh.source = path;
    for (std::string& w : mesh.report.warnings) w = path + ": " + w;
    if (soup.other_primitives)
        mesh.report.warnings.push_back(path + ": " + std::to_string(soup.other_primitives) +
                                       " points or lines ignored (not surfaces)");
    return mesh;
}

}  // namespace fountain::geometry
