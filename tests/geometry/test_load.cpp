// load_mesh on small files written here: formats, node transforms, and a
// GeometryError naming the file for every kind of bad input.
#include "mesh_checks.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

using namespace fountain::geometry;
namespace fs = std::filesystem;

namespace {

class Load : public ::testing::Test {
protected:
    void SetUp() override {
        // Per process and test, so concurrent runs do not share files.
        dir_ = fs::temp_directory_path() /
               ("fountain_geometry_" + std::to_string(getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string write(const std::string& file, const std::string& text) {
        const std::string path = (dir_ / file).string();
        std::ofstream(path, std::ios::binary) << text;
        return path;
    }

    // The load fails with a GeometryError whose message starts with the path.
    void expect_error(const std::string& path, const std::string& fragment, const Transform& transform = {}) {
        try {
            load_mesh("m", path, transform);
            ADD_FAILURE() << "no error for " << path;
        } catch (const GeometryError& e) {
            const std::string what = e.what();
            EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
            EXPECT_NE(what.find(fragment), std::string::npos) << what;
        }
    }

    fs::path dir_;
};

// A unit cube with per-face normals and UVs: 24 distinct (position, normal,
// uv) corners that JoinIdenticalVertices alone would keep apart.
const char* kCubeObj = R"(# cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 0 1 0
vn -1 0 0
vn 1 0 0
f 1/1/1 4/2/1 3/3/1 2/4/1
f 5/1/2 6/2/2 7/3/2 8/4/2
f 1/1/3 2/2/3 6/3/3 5/4/3
f 4/1/4 8/2/4 7/3/4 3/4/4
f 1/1/5 5/2/5 8/3/5 4/4/5
f 2/1/6 3/2/6 7/3/6 6/4/6
)";

void expect_closed_unit_cube(const Mesh& m) {
    EXPECT_EQ(m.vertex_count(), 8u);
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_EQ(m.report.open_edges, 0u);
    EXPECT_NEAR(test::signed_volume(m), 1.0, 1e-9);
    test::expect_symmetric_adjacency(m);
}

}  // namespace

TEST_F(Load, ObjWithNormalsAndUvsWelds) {
    const std::string path = write("cube.obj", kCubeObj);
    const Mesh m = load_mesh("cube", path, {});
    EXPECT_EQ(m.name, "cube");
    EXPECT_EQ(m.source, path);
    expect_closed_unit_cube(m);
}

TEST_F(Load, TransformMovesKnownVertex) {
    Transform t;
    t.scale = {2, 2, 2};
    t.rotate_deg = {0, 0, 90};
    t.translate = {10, 0, 0};
    const Mesh m = load_mesh("cube", write("cube.obj", kCubeObj), t);
    // Corner (1,0,0) -> (2,0,0) -> (0,2,0) -> (10,2,0).
    bool found = false;
    for (uint32_t i = 0; i < m.vertex_count(); ++i)
        found |= (Eigen::Map<const Eigen::Vector3d>(&m.vertices[3 * i]) - Eigen::Vector3d(10, 2, 0)).norm() < 1e-12;
    EXPECT_TRUE(found);
    EXPECT_LT((m.bounds_min - Eigen::Vector3d(8, 0, 0)).norm(), 1e-12);
    EXPECT_LT((m.bounds_max - Eigen::Vector3d(10, 2, 2)).norm(), 1e-12);
    EXPECT_NEAR(test::signed_volume(m), 8.0, 1e-9);
}

TEST_F(Load, AsciiPly) {
    const std::string path = write("cube.ply", R"(ply
format ascii 1.0
element vertex 8
property float x
property float y
property float z
element face 6
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
1 1 0
0 1 0
0 0 1
1 0 1
1 1 1
0 1 1
4 0 3 2 1
4 4 5 6 7
4 0 1 5 4
4 3 7 6 2
4 0 4 7 3
4 1 2 6 5
)");
    expect_closed_unit_cube(load_mesh("cube", path, {}));
}

TEST_F(Load, AsciiStlTriangleSoupWelds) {
    std::vector<double> v;
    std::vector<uint32_t> t;
    test::cube_soup(v, t);
    std::string stl = "solid cube\n";
    for (size_t f = 0; f < t.size(); f += 3) {
        stl += " facet normal 0 0 0\n  outer loop\n";
        for (int k = 0; k < 3; ++k)
            stl += "   vertex " + std::to_string(v[3 * t[f + k]]) + " " + std::to_string(v[3 * t[f + k] + 1]) + " " +
                   std::to_string(v[3 * t[f + k] + 2]) + "\n";
        stl += "  endloop\n endfacet\n";
    }
    stl += "endsolid cube\n";
    expect_closed_unit_cube(load_mesh("cube", write("cube.stl", stl), {}));
}

TEST_F(Load, BinaryStl) {
    std::vector<double> v;
    std::vector<uint32_t> t;
    test::cube_soup(v, t);
    std::string stl(80, ' ');  // header; must not start with "solid"
    const auto put = [&stl](const void* data, size_t n) { stl.append(static_cast<const char*>(data), n); };
    const uint32_t count = static_cast<uint32_t>(t.size() / 3);
    put(&count, 4);
    for (size_t f = 0; f < t.size(); f += 3) {
        float rec[12] = {};  // normal (left zero), then three corners
        for (int k = 0; k < 9; ++k) rec[3 + k] = static_cast<float>(v[3 * t[f + k / 3] + k % 3]);
        put(rec, sizeof rec);
        const uint16_t attr = 0;
        put(&attr, 2);
    }
    expect_closed_unit_cube(load_mesh("cube", write("cube_bin.stl", stl), {}));
}

TEST_F(Load, MirroringTransformKeepsNormalsOutward) {
    Transform t;
    t.scale = {-1, 1, 1};
    const Mesh m = load_mesh("cube", write("cube.obj", kCubeObj), t);
    EXPECT_NEAR(test::signed_volume(m), 1.0, 1e-9);
    EXPECT_EQ(m.bounds_min.x(), -1.0);
}

TEST_F(Load, ZeroScaleIsAnError) {
    Transform t;
    t.scale = {1, 0, 1};
    expect_error(write("cube.obj", kCubeObj), "zero scale", t);
}

TEST_F(Load, GltfNodeTransformsAreApplied) {
    // One triangle (0,0,0) (1,0,0) (0,1,0) as float32 positions, instanced
    // by a node translated by (0,0,5) under a root scaled by 2.
    const char* buffer =  // base64 of 9 little-endian floats
        "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA";
    const std::string gltf = std::string(R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{"scale": [2, 2, 2], "children": [1]}, {"translation": [0, 0, 5], "mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)") +
                             buffer + R"("}]
})";
    const Mesh m = load_mesh("tri", write("tri.gltf", gltf), {});
    ASSERT_EQ(m.triangle_count(), 1u);
    EXPECT_LT((m.bounds_min - Eigen::Vector3d(0, 0, 10)).norm(), 1e-12);
    EXPECT_LT((m.bounds_max - Eigen::Vector3d(2, 2, 10)).norm(), 1e-12);
    EXPECT_EQ(m.report.open_edges, 3u);
}

TEST_F(Load, MissingFile) { expect_error((dir_ / "nope.obj").string(), "not found"); }

TEST_F(Load, Directory) { expect_error(dir_.string(), "not a regular file"); }

TEST_F(Load, EmptyFile) { expect_error(write("empty.obj", ""), "empty"); }

TEST_F(Load, TextFileIsNotAMesh) {
    expect_error(write("notes.txt", "These are my notes about the fountain.\n"), "not a readable mesh");
}

TEST_F(Load, TextWithMeshExtension) {
    const std::string path = write("notes.obj", "These are my notes about the fountain.\n");
    EXPECT_THROW(load_mesh("m", path, {}), GeometryError);
    expect_error(path, "");
}

TEST_F(Load, BinaryGarbage) {
    std::string junk;
    for (int i = 0; i < 4096; ++i) junk.push_back(static_cast<char>((i * 2654435761u) >> 24));
    for (const char* ext : {"a.stl", "b.ply", "c.glb", "d.obj"}) expect_error(write(ext, junk), "");
}

TEST_F(Load, NanVertex) {
    expect_error(write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "not finite");
}

TEST_F(Load, InfiniteVertexInPly) {
    expect_error(write("inf.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                  "end_header\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n"),
                 "not finite");
}

TEST_F(Load, OnlyPointsAndLines) {
    expect_error(write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\np 1\n"), "no triangles");
}

TEST_F(Load, AllTrianglesDegenerate) {
    expect_error(write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), "no usable triangle");
}

TEST_F(Load, WarningsNameTheFile) {
    const std::string path = write("square.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    const Mesh m = load_mesh("square", path, {});
    ASSERT_FALSE(m.report.warnings.empty());
    EXPECT_EQ(m.report.warnings[0].rfind(path + ": ", 0), 0u) << m.report.warnings[0];
}
