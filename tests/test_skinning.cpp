// Animated meshes: the glTF samplers against the spec's formulas, linear-blend skinning against
// a hand-computed two-bone pose, the Blender arm fixture against Blender's own pose of frame 12,
// and the OBJ reader.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <tiny_gltf.h>

#include "solver/anim/clip_sampler.h"
#include "solver/anim/gltf_rig.h"
#include "solver/anim/obj_mesh.h"
#include "solver/core/errors.h"

namespace stoke {
namespace {

namespace fs = std::filesystem;

std::string tempPath(const std::string& name)
{
    const fs::path dir = fs::temp_directory_path() / "stoke_test_anim";
    fs::create_directories(dir);
    return (dir / name).string();
}

// Builds a small glTF in memory and writes it with tinygltf's own writer.
struct GltfBuilder {
    tinygltf::Model model;

    GltfBuilder()
    {
        model.asset.version = "2.0";
        model.buffers.emplace_back();
    }
    int accessor(const std::vector<float>& values, int type)
    {
        std::vector<unsigned char>& data = model.buffers[0].data;
        tinygltf::BufferView bv;
        bv.buffer = 0;
        bv.byteOffset = data.size();
        bv.byteLength = values.size() * sizeof(float);
        const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
        data.insert(data.end(), bytes, bytes + bv.byteLength);
        model.bufferViews.push_back(bv);
        tinygltf::Accessor a;
        a.bufferView = int(model.bufferViews.size()) - 1;
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.type = type;
        a.count = values.size() / size_t(tinygltf::GetNumComponentsInType(uint32_t(type)));
        if (type == TINYGLTF_TYPE_SCALAR) {
            a.minValues = {*std::min_element(values.begin(), values.end())};
            a.maxValues = {*std::max_element(values.begin(), values.end())};
        }
        if (type == TINYGLTF_TYPE_VEC3) {
            a.minValues = {1e30, 1e30, 1e30};
            a.maxValues = {-1e30, -1e30, -1e30};
            for (size_t n = 0; n < values.size(); ++n) {
                a.minValues[n % 3] = std::min(a.minValues[n % 3], double(values[n]));
                a.maxValues[n % 3] = std::max(a.maxValues[n % 3], double(values[n]));
            }
        }
        model.accessors.push_back(a);
        return int(model.accessors.size()) - 1;
    }
    int node(const std::string& name, std::vector<double> translation = {})
    {
        tinygltf::Node n;
        n.name = name;
        n.translation = std::move(translation);
        model.nodes.push_back(n);
        return int(model.nodes.size()) - 1;
    }
    void channel(tinygltf::Animation* anim, int node, const std::string& path, const std::string& interp,
                 const std::vector<float>& times, const std::vector<float>& values)
    {
        tinygltf::AnimationSampler s;
        s.input = accessor(times, TINYGLTF_TYPE_SCALAR);
        s.output = accessor(values, path == "rotation" ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3);
        s.interpolation = interp;
        anim->samplers.push_back(s);
        tinygltf::AnimationChannel c;
        c.sampler = int(anim->samplers.size()) - 1;
        c.target_node = node;
        c.target_path = path;
        anim->channels.push_back(c);
    }
    std::string write(const std::string& name)
    {
        const std::string path = tempPath(name);
        tinygltf::TinyGLTF writer;
        EXPECT_TRUE(writer.WriteGltfSceneToFile(&model, path, true, true, true, false));
        return path;
    }
};

// The two-bone rig of SkinningTest: root "Rig" at (0.5, 0, 0) holding joint "a" at its origin,
// whose child "b" sits 1 m up; one triangle whose first vertex c = (0.5, 2, 0) is bound to a and b
// with weights 0.3 and 0.7. Clip "Bend" moves the root to (1.5, 0, 0) and turns b by 90 degrees
// about z, both linearly over one second.
std::string writeTwoBoneRig()
{
    GltfBuilder b;
    const int rig = b.node("Rig", {0.5, 0.0, 0.0});
    const int a = b.node("a");
    const int bb = b.node("b", {0.0, 1.0, 0.0});
    const int body = b.node("Body");
    b.model.nodes[size_t(rig)].children = {a, body};
    b.model.nodes[size_t(a)].children = {bb};

    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = b.accessor({0.5f, 2.f, 0.f, 0.6f, 2.f, 0.f, 0.5f, 2.f, 0.1f}, TINYGLTF_TYPE_VEC3);
    prim.attributes["JOINTS_0"] = b.accessor({0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0}, TINYGLTF_TYPE_VEC4);
    prim.attributes["WEIGHTS_0"] =
        b.accessor({0.3f, 0.7f, 0, 0, 0.3f, 0.7f, 0, 0, 0.3f, 0.7f, 0, 0}, TINYGLTF_TYPE_VEC4);
    tinygltf::Mesh mesh;
    mesh.name = "tri";
    mesh.primitives.push_back(prim);
    b.model.meshes.push_back(mesh);
    b.model.nodes[size_t(body)].mesh = 0;
    b.model.nodes[size_t(body)].skin = 0;

    // Inverse bind matrices: the inverses of the rest globals, translations by -(0.5, 0, 0) and
    // -(0.5, 1, 0) (column-major).
    tinygltf::Skin skin;
    skin.joints = {a, bb};
    skin.inverseBindMatrices = b.accessor({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.5f, 0, 0, 1,  //
                                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.5f, -1, 0, 1},
                                          TINYGLTF_TYPE_MAT4);
    b.model.skins.push_back(skin);

    tinygltf::Animation anim;
    anim.name = "Bend";
    const float s = float(std::sqrt(0.5));
    b.channel(&anim, rig, "translation", "LINEAR", {0.f, 1.f}, {0.5f, 0, 0, 1.5f, 0, 0});
    b.channel(&anim, bb, "rotation", "LINEAR", {0.f, 1.f}, {0, 0, 0, 1, 0, 0, s, s});
    b.model.animations.push_back(anim);

    tinygltf::Scene scene;
    scene.nodes = {rig};
    b.model.scenes.push_back(scene);
    b.model.defaultScene = 0;
    return b.write("two_bone.gltf");
}

TEST(SkinningTest, TwoBoneVertexLandsWhereTheFormulaSays)
{
    const Rig rig = Rig::load(writeTwoBoneRig());
    const int clip = rig.findClip("Bend");
    ASSERT_GE(clip, 0);
    std::vector<Vec3d> p;

    // At rest the skinning matrices are the identity: the vertex stays at c.
    rig.pose(clip, 0.0, &p);
    EXPECT_NEAR(p[0].x, 0.5, 1e-6);
    EXPECT_NEAR(p[0].y, 2.0, 1e-6);

    // t = 1 s: N_n,a N_r,a^-1 c = c + (1, 0, 0) = (1.5, 2, 0); b turned 90 degrees about its joint
    // at (1.5, 1, 0) takes c (1 m above it) to (0.5, 1, 0). 0.3 and 0.7 of each: (0.8, 1.3, 0).
    rig.pose(clip, 1.0, &p);
    EXPECT_NEAR(p[0].x, 0.8, 1e-6);
    EXPECT_NEAR(p[0].y, 1.3, 1e-6);
    EXPECT_NEAR(p[0].z, 0.0, 1e-6);

    // t = 0.5 s: the root at (1, 0, 0), b slerped to 45 degrees.
    rig.pose(clip, 0.5, &p);
    const double r = std::sqrt(0.5);
    EXPECT_NEAR(p[0].x, 0.3 * 1.0 + 0.7 * (1.0 - r), 1e-6);
    EXPECT_NEAR(p[0].y, 0.3 * 2.0 + 0.7 * (1.0 + r), 1e-6);
    EXPECT_NEAR(p[0].z, 0.0, 1e-6);
}

TEST(SkinningTest, BlenderArmAtHalfASecondMatchesBlendersFrame12)
{
    const std::string dir = std::string(STOKE_SOURCE_DIR) + "/tests/data/";
    const Rig rig = Rig::load(dir + "arm_wave.gltf");
    const int clip = rig.findClip("Wave");
    ASSERT_GE(clip, 0);
    EXPECT_NEAR(rig.clips()[size_t(clip)].endSeconds, 2.0, 1e-6);
    const TriangleMesh blender = readObjMesh(dir + "arm_wave_frame12.obj");
    std::vector<Vec3d> p;
    rig.pose(clip, 12.0 / 24.0, &p);
    ASSERT_EQ(p.size(), blender.positions.size());
    double worst = 0.0;
    for (size_t v = 0; v < p.size(); ++v) {
        const Vec3d& q = blender.positions[v];
        worst = std::max(worst, std::sqrt((p[v].x - q.x) * (p[v].x - q.x) + (p[v].y - q.y) * (p[v].y - q.y) +
                                          (p[v].z - q.z) * (p[v].z - q.z)));
    }
    EXPECT_LT(worst, 1e-5) << "largest distance from Blender's pose, m";
    // And the arm did move: frame 12 is not the rest pose.
    double moved = 0.0;
    for (size_t v = 0; v < p.size(); ++v) {
        const Vec3d& r = rig.restMesh().positions[v];
        moved = std::max(moved, std::sqrt((p[v].x - r.x) * (p[v].x - r.x) + (p[v].y - r.y) * (p[v].y - r.y) +
                                          (p[v].z - r.z) * (p[v].z - r.z)));
    }
    EXPECT_GT(moved, 0.05);
}

ClipSampler sampler(SamplerInterpolation interp, int width, std::vector<double> times, std::vector<double> values)
{
    ClipSampler s;
    s.interpolation = interp;
    s.width = width;
    s.times = std::move(times);
    s.values = std::move(values);
    return s;
}

TEST(ClipSamplerTest, StepHoldsEachKeyUntilTheNext)
{
    const ClipSampler s = sampler(SamplerInterpolation::Step, 3, {0, 1, 2}, {0, 0, 0, 1, 0, 0, 3, 0, 0});
    const double t[] = {-1, 0, 0.5, 1, 1.999, 2, 2.5}, want[] = {0, 0, 0, 1, 1, 3, 3};
    for (size_t n = 0; n < 7; ++n) {
        double v[3];
        s.sample(t[n], v);
        EXPECT_DOUBLE_EQ(v[0], want[n]) << "t = " << t[n];
    }
}

TEST(ClipSamplerTest, LinearInterpolatesBetweenKeysAndClampsOutside)
{
    const ClipSampler s = sampler(SamplerInterpolation::Linear, 3, {0, 1, 2}, {0, 0, 0, 1, 0, 0, 3, 0, 0});
    const double t[] = {-1, 0, 0.25, 1, 1.5, 2, 9}, want[] = {0, 0, 0.25, 1, 2, 3, 3};
    for (size_t n = 0; n < 7; ++n) {
        double v[3];
        s.sample(t[n], v);
        EXPECT_NEAR(v[0], want[n], 1e-12) << "t = " << t[n];
    }
}

TEST(ClipSamplerTest, CubicSplineIsTheSpecsHermiteWithScaledTangents)
{
    // Keys at 0 and 2 s with values 0 and 1, out-tangent 2/s at the first, in-tangent 0 at the second:
    // p(s) = h10 (2 td) + h01 with td = 2, s = t / 2.
    const ClipSampler c = sampler(SamplerInterpolation::CubicSpline, 3, {0, 2},
                                  {9, 9, 9, /*value*/ 0, 0, 0, /*out*/ 2, 0, 0,  //
                                   /*in*/ 0, 0, 0, /*value*/ 1, 0, 0, 9, 9, 9});
    for (double t : {0.0, 0.5, 1.0, 1.7, 2.0}) {
        const double s = t / 2.0;
        const double want = (s * s * s - 2 * s * s + s) * 2.0 * 2.0 + (-2 * s * s * s + 3 * s * s);
        double v[3];
        c.sample(t, v);
        EXPECT_NEAR(v[0], want, 1e-12) << "t = " << t;
    }
}

TEST(ClipSamplerTest, RotationsStayUnitLengthAndLinearIsSlerp)
{
    const double h = std::sqrt(0.5);
    // Identity to 90 degrees about z (x, y, z, w order, as glTF stores them).
    const ClipSampler lin = sampler(SamplerInterpolation::Linear, 4, {0, 1}, {0, 0, 0, 1, 0, 0, h, h});
    const ClipSampler cub = sampler(SamplerInterpolation::CubicSpline, 4, {0, 1},
                                    {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0.5, 0, 0, 0, 0.5, 0, 0, 0, h, h, 0, 0, 0, 0});
    for (double t = 0.0; t <= 1.0; t += 0.125) {
        double q[4], c[4];
        lin.sample(t, q);
        cub.sample(t, c);
        EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12);
        EXPECT_NEAR(c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3], 1.0, 1e-12);
        // Slerp turns at a constant rate: the angle at t is 90 t degrees.
        EXPECT_NEAR(2.0 * std::atan2(q[2], q[3]), t * M_PI / 2.0, 1e-9) << "t = " << t;
    }
}

TEST(GltfRigTest, MissingOrBrokenFilesNameTheFile)
{
    const std::string missing = tempPath("no_such_character.gltf");
    try {
        Rig::load(missing);
        FAIL() << "expected a SceneError";
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(missing + ": not a readable glTF 2.0 file (", 0), 0u) << e.what();
    }
    const std::string junk = tempPath("junk.gltf");
    std::ofstream(junk) << "{ not json";
    EXPECT_THROW(Rig::load(junk), SceneError);
}

TEST(ObjMeshTest, FansPolygonsAndResolvesNegativeIndices)
{
    const std::string path = tempPath("quad.obj");
    std::ofstream(path) << "# a unit quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1/1 2//2 -2 -1\n";
    const TriangleMesh m = readObjMesh(path);
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangles[1][1], 2u);
    EXPECT_EQ(m.triangles[1][2], 3u);

    const std::string bad = tempPath("bad.obj");
    std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
    try {
        readObjMesh(bad);
        FAIL() << "expected a SceneError";
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()), bad + ":3: vertex index 7 is out of range (2 vertices so far)");
    }
}

}  // namespace
}  // namespace stoke
