// Tests of the OpenVDB frame cache and of atomic file replacement: a frame written with each
// compression, in full and half precision, reads back through OpenVDB itself with the grid names,
// classes, placement (voxel centres at cell centres, Museth 2013 / OpenVDB linear transforms),
// values, sparsity and metadata we wrote; a failed write never damages the file it would replace.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "solver/core/errors.h"
#include "solver/core/up_axis.h"
#include "solver/io/atomic_file.h"
#include "solver/io/vdb_cache.h"
#include "tests/vdb_test_bytes.h"

namespace fs = std::filesystem;

namespace stoke {
namespace {

// A fresh folder per test, removed afterwards.
class TempDir {
public:
    TempDir()
    {
        static int counter = 0;
        mPath = (fs::temp_directory_path() /
                 ("stoke_test_io." + std::to_string(long(::getpid())) + "." +
                  std::to_string(counter++)))
                    .string();
        fs::remove_all(mPath);
        fs::create_directories(mPath);
    }
    ~TempDir()
    {
        std::error_code ec;
        fs::remove_all(mPath, ec);
    }
    std::string file(const std::string& name) const { return mPath + "/" + name; }
    const std::string& path() const { return mPath; }

private:
    std::string mPath;
};

std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream out(path, std::ios::binary);
    out << text;
}

// Files in `dir` whose names start with `prefix` (leftover temporaries).
std::vector<std::string> filesStartingWith(const std::string& dir, const std::string& prefix)
{
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name.rfind(prefix, 0) == 0) out.push_back(name);
    }
    return out;
}

std::string ioErrorMessage(const std::function<void()>& f)
{
    try {
        f();
    } catch (const IoError& e) {
        return e.what();
    }
    return "<no IoError thrown>";
}

constexpr float kAmbientK = 293.15f;

// A smoke puff: a Gaussian blob of density and heat with a swirling velocity, on a small grid whose
// counts are not multiples of the 8^3 VDB leaf, so partial leaves are exercised.
struct TestFrame {
    GridSpec grid;
    Array3f density, temperature;
    Array3<Vec3> vel;
    FrameFields fields;

    explicit TestFrame(int nx = 12, int ny = 10, int nz = 8)
    {
        grid.nx = nx;
        grid.ny = ny;
        grid.nz = nz;
        grid.dx = 0.05f;
        grid.origin = Vec3(-0.3f, 0.1f, 0.2f);
        density.resize(nx, ny, nz);
        temperature.resize(nx, ny, nz);
        vel.resize(nx, ny, nz);
        const Vec3 centre = grid.origin + Vec3(6.3f, 4.7f, 3.9f) * grid.dx;
        const float sigma = 1.5f * grid.dx;
        for (int k = 0; k < nz; ++k) {
            for (int j = 0; j < ny; ++j) {
                for (int i = 0; i < nx; ++i) {
                    const Vec3 d = grid.cellCentreWorld(i, j, k) - centre;
                    const float g = std::exp(-dot(d, d) / (2.f * sigma * sigma));
                    density(i, j, k) = g;
                    temperature(i, j, k) = kAmbientK + 900.f * g;
                    vel(i, j, k) = Vec3(-d.y, d.x, 0.3f * grid.dx) * (40.f * g);
                }
            }
        }
        fields.grid = grid;
        fields.scalars.push_back({"density", &density, 0.f, 1e-3f});
        fields.scalars.push_back({"temperature", &temperature, kAmbientK, 0.5f});
        fields.vectors.push_back({"vel", &vel, 1e-3f});
        fields.numberMeta["frame"] = 7.0;
        fields.numberMeta["time"] = 7.0 / 24.0;
        fields.numberMeta["dx"] = 0.05;
        fields.stringMeta["scene"] = "plume";
        fields.stringMeta["stoke_version"] = "0.1.0";
    }
    TestFrame(const TestFrame&) = delete;
    TestFrame& operator=(const TestFrame&) = delete;

    size_t expectedActive(const ScalarField& f) const
    {
        size_t n = 0;
        for (size_t c = 0; c < f.values->size(); ++c) {
            n += std::abs((*f.values)[c] - f.background) > f.activeTolerance;
        }
        return n;
    }
    size_t expectedActive(const VectorField& f) const
    {
        size_t n = 0;
        for (size_t c = 0; c < f.values->size(); ++c) {
            n += length((*f.values)[c]) > f.activeTolerance;
        }
        return n;
    }
};

openvdb::GridBase::Ptr readGridDirectly(const std::string& path, const std::string& name)
{
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open(false);
    openvdb::GridBase::Ptr grid = file.readGrid(name);
    file.close();
    return grid;
}

// --- round trip -------------------------------------------------------------------------------

struct RoundTripCase {
    Compression compression;
    bool half;
    const char* compressionWord;  // what OpenVDB records in the grid's file_compression metadata
};

class VdbRoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(VdbRoundTrip, GridsValuesPlacementAndMetadataReadBack)
{
    const RoundTripCase param = GetParam();
    TempDir dir;
    TestFrame frame;
    const std::string path = dir.file("frame.0007.vdb");
    writeFrameVdb(path, frame.fields, param.half, param.compression);

    // Grid list: names, types, classes, placement, sparsity.
    const std::vector<VdbGridInfo> info = listVdbGrids(path);
    ASSERT_EQ(info.size(), 3u);
    const Vec3 centre0 = frame.grid.origin + Vec3(0.5f, 0.5f, 0.5f) * frame.grid.dx;
    const char* names[] = {"density", "temperature", "vel"};
    const char* types[] = {"float", "float", "vec3s"};
    const char* classes[] = {"fog volume", "fog volume", "unknown"};
    const size_t active[] = {frame.expectedActive(frame.fields.scalars[0]),
                             frame.expectedActive(frame.fields.scalars[1]),
                             frame.expectedActive(frame.fields.vectors[0])};
    for (int g = 0; g < 3; ++g) {
        SCOPED_TRACE(names[g]);
        EXPECT_EQ(info[g].name, names[g]);
        EXPECT_EQ(info[g].valueType, types[g]);
        EXPECT_EQ(info[g].gridClass, classes[g]);
        EXPECT_NEAR(info[g].voxelSize, 0.05, 1e-6);
        // Voxel (0,0,0)'s centre is the world cell centre origin + dx/2 (1e-6 m).
        EXPECT_NEAR(info[g].indexToWorldOrigin.x, centre0.x, 1e-6);
        EXPECT_NEAR(info[g].indexToWorldOrigin.y, centre0.y, 1e-6);
        EXPECT_NEAR(info[g].indexToWorldOrigin.z, centre0.z, 1e-6);
        EXPECT_EQ(info[g].activeVoxels, active[g]);
        // Sparse: the blob's far corners are below tolerance, so not every cell is stored.
        EXPECT_GT(info[g].activeVoxels, 0u);
        EXPECT_LT(info[g].activeVoxels, frame.grid.cellCount());
    }

    // Scalar values: exact in float, within half precision (2^-11 relative, test 1e-3) in half.
    // Cells within tolerance of the background read the background (exactly, or its half value).
    for (const ScalarField& f : frame.fields.scalars) {
        SCOPED_TRACE(f.name);
        const Array3f back = readVdbFloatGrid(path, f.name, frame.grid);
        ASSERT_TRUE(back.sameShape(*f.values));
        size_t bad = 0;
        double maxRel = 0.0;
        for (size_t c = 0; c < back.size(); ++c) {
            const float v = (*f.values)[c];
            const bool on = std::abs(v - f.background) > f.activeTolerance;
            const float expected = on ? v : f.background;
            const double rel =
                std::abs(double(back[c]) - expected) / std::max(std::abs(expected), 1e-30f);
            maxRel = std::max(maxRel, rel);
            bad += param.half ? !(rel <= 1e-3) : back[c] != expected;
        }
        EXPECT_EQ(bad, 0u) << "max relative error " << maxRel;
        if (param.half) {
            std::printf("    [%s half] max relative error %.3g\n", f.name.c_str(), maxRel);
        }
    }

    // Vector grid through OpenVDB directly: type, vector semantics, values.
    openvdb::GridBase::Ptr base = readGridDirectly(path, "vel");
    openvdb::Vec3SGrid::Ptr vel = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base);
    ASSERT_TRUE(vel);
    EXPECT_EQ(vel->getVectorType(), openvdb::VEC_CONTRAVARIANT_RELATIVE);
    EXPECT_EQ(vel->saveFloatAsHalf(), param.half);
    EXPECT_EQ(vel->background(), openvdb::Vec3s(0.f, 0.f, 0.f));
    {
        auto acc = vel->getConstAccessor();
        size_t bad = 0;
        for (int k = 0; k < frame.grid.nz; ++k) {
            for (int j = 0; j < frame.grid.ny; ++j) {
                for (int i = 0; i < frame.grid.nx; ++i) {
                    const Vec3 v = frame.vel(i, j, k);
                    const bool on = length(v) > 1e-3f;
                    const openvdb::Vec3s b = acc.getValue(openvdb::Coord(i, j, k));
                    EXPECT_EQ(acc.isValueOn(openvdb::Coord(i, j, k)), on);
                    for (int a = 0; a < 3; ++a) {
                        const float expected = on ? v[a] : 0.f;
                        // Half: 2^-11 relative (test 1e-3) plus 1e-7 m/s for half subnormals.
                        const float tol = 1e-3f * std::abs(expected) + 1e-7f;
                        bad += param.half ? !(std::abs(b[a] - expected) <= tol)
                                          : b[a] != expected;
                    }
                }
            }
        }
        EXPECT_EQ(bad, 0u);
    }
    // Per-grid metadata (what tools that show grid metadata see) and the compression used.
    EXPECT_EQ(vel->metaValue<double>("frame"), 7.0);
    EXPECT_EQ(vel->metaValue<std::string>("scene"), "plume");
    EXPECT_NE(vel->metaValue<std::string>(openvdb::GridBase::META_FILE_COMPRESSION).find(
                  param.compressionWord),
              std::string::npos)
        << vel->metaValue<std::string>(openvdb::GridBase::META_FILE_COMPRESSION);

    // File metadata, numbers with enough digits to round-trip exactly.
    const std::map<std::string, std::string> meta = readVdbMetadata(path);
    ASSERT_EQ(meta.count("frame"), 1u);
    EXPECT_EQ(std::stod(meta.at("frame")), 7.0);
    EXPECT_EQ(std::stod(meta.at("time")), 7.0 / 24.0);
    EXPECT_EQ(std::stod(meta.at("dx")), 0.05);
    EXPECT_EQ(meta.at("scene"), "plume");
    EXPECT_EQ(meta.at("stoke_version"), "0.1.0");

    EXPECT_TRUE(filesStartingWith(dir.path(), "frame.0007.vdb.tmp.").empty());
}

INSTANTIATE_TEST_SUITE_P(
    AllCompressions, VdbRoundTrip,
    ::testing::Values(RoundTripCase{Compression::Blosc, false, "blosc"},
                      RoundTripCase{Compression::Blosc, true, "blosc"},
                      RoundTripCase{Compression::Zip, false, "zip"},
                      RoundTripCase{Compression::Zip, true, "zip"},
                      RoundTripCase{Compression::None, false, "none"},
                      RoundTripCase{Compression::None, true, "none"}),
    [](const ::testing::TestParamInfo<RoundTripCase>& p) {
        return std::string(p.param.compressionWord) + (p.param.half ? "Half" : "Float");
    });

// Only 8^3 blocks that hold an active voxel become leaves: a small puff in a 40^3 box stores a
// few leaves, not the 125 a dense grid would.
TEST(VdbCache, OnlyBlocksWithActiveVoxelsBecomeLeaves)
{
    TempDir dir;
    TestFrame frame(40, 40, 40);
    const std::string path = dir.file("sparse.vdb");
    writeFrameVdb(path, frame.fields, false, Compression::Blosc);

    const ScalarField& density = frame.fields.scalars[0];
    std::set<std::tuple<int, int, int>> blocks;
    for (int k = 0; k < 40; ++k) {
        for (int j = 0; j < 40; ++j) {
            for (int i = 0; i < 40; ++i) {
                if (std::abs(frame.density(i, j, k)) > density.activeTolerance) {
                    blocks.insert({i / 8, j / 8, k / 8});
                }
            }
        }
    }
    openvdb::FloatGrid::Ptr grid =
        openvdb::gridPtrCast<openvdb::FloatGrid>(readGridDirectly(path, "density"));
    ASSERT_TRUE(grid);
    EXPECT_EQ(size_t(grid->tree().leafCount()), blocks.size());
    EXPECT_LT(blocks.size(), 125u);
    EXPECT_EQ(size_t(grid->activeVoxelCount()), frame.expectedActive(density));
}

TEST(VdbCache, SameFrameGivesSameBytesAndOtherContentAnotherUuid)
{
    // OpenVDB stamps each archive with a random UUID; ours is a hash of the content, so the same
    // frame written twice is byte-identical (determinism) and a different frame differs there too.
    TempDir dir;
    TestFrame frame;
    writeFrameVdb(dir.file("a.vdb"), frame.fields, false, Compression::Blosc);
    writeFrameVdb(dir.file("b.vdb"), frame.fields, false, Compression::Blosc);
    const std::string a = readBytes(dir.file("a.vdb"));
    EXPECT_EQ(a, readBytes(dir.file("b.vdb")));
    frame.density(1, 1, 1) += 0.5f;
    writeFrameVdb(dir.file("c.vdb"), frame.fields, false, Compression::Blosc);
    const std::string c = readBytes(dir.file("c.vdb"));
    EXPECT_NE(a.substr(21, 36), c.substr(21, 36));
    EXPECT_EQ('-', c[21 + 8]) << "the UUID keeps its shape";
    ASSERT_TRUE(readGridDirectly(dir.file("c.vdb"), "density")) << "the file still reads";
}

// --- paths ------------------------------------------------------------------------------------

TEST(VdbCache, CacheFramePathPadsFramesToFourDigits)
{
    EXPECT_EQ(cacheFramePath("/out", "plume", 7), "/out/cache/plume.0007.vdb");
    EXPECT_EQ(cacheFramePath("/out", "plume", 0), "/out/cache/plume.0000.vdb");
    EXPECT_EQ(cacheFramePath("out", "fire", 123), "out/cache/fire.0123.vdb");
    EXPECT_EQ(cacheFramePath("out", "fire", 9999), "out/cache/fire.9999.vdb");
    EXPECT_EQ(cacheFramePath("out", "fire", 12345), "out/cache/fire.12345.vdb");
}

TEST(AtomicFile, MakeDirectoriesCreatesParentsAndNamesTheFolderOnFailure)
{
    TempDir dir;
    const std::string nested = dir.file("a/b/c");
    makeDirectories(nested);
    EXPECT_TRUE(fs::is_directory(nested));
    makeDirectories(nested);  // already there: fine

    writeText(dir.file("plain"), "x");
    const std::string under = dir.file("plain/sub");
    const std::string msg = ioErrorMessage([&] { makeDirectories(under); });
    EXPECT_EQ(msg.rfind(under + ": could not create the folder (", 0), 0u) << msg;
}

// --- atomicity --------------------------------------------------------------------------------

TEST(AtomicFile, ThrowingWriterLeavesExistingFileByteIdenticalAndNoTemporary)
{
    TempDir dir;
    const std::string path = dir.file("data.bin");
    const std::string old = std::string("old contents\n") + std::string(1000, '\x7f');
    writeText(path, old);

    const std::string msg = ioErrorMessage([&] {
        writeFileAtomically(path, [](const std::string& tmp) {
            std::ofstream out(tmp, std::ios::binary);
            out << "half a new fi";
            out.flush();
            throw std::runtime_error("disk on fire");
        });
    });
    EXPECT_EQ(msg, path + ": could not write (disk on fire)");
    EXPECT_EQ(readBytes(path), old);
    EXPECT_TRUE(filesStartingWith(dir.path(), "data.bin.tmp.").empty());
}

TEST(AtomicFile, SuccessfulWriteReplacesTheFileAndLeavesNoTemporary)
{
    TempDir dir;
    const std::string path = dir.file("data.bin");
    writeText(path, "old");
    std::string tmpSeen;
    writeFileAtomically(path, [&](const std::string& tmp) {
        tmpSeen = tmp;
        std::ofstream out(tmp, std::ios::binary);
        out << "new";
    });
    EXPECT_EQ(readBytes(path), "new");
    EXPECT_EQ(tmpSeen, path + ".tmp." + std::to_string(long(::getpid())));
    EXPECT_TRUE(filesStartingWith(dir.path(), "data.bin.tmp.").empty());
}

TEST(AtomicFile, FailedRenameRemovesTheTemporary)
{
    TempDir dir;
    const std::string path = dir.file("taken");
    fs::create_directories(path + "/inside");  // a non-empty folder: rename(2) cannot replace it
    const std::string msg = ioErrorMessage([&] {
        writeFileAtomically(path, [](const std::string& tmp) { writeText(tmp, "x"); });
    });
    EXPECT_EQ(msg.rfind(path + ": could not write (rename from ", 0), 0u) << msg;
    EXPECT_TRUE(filesStartingWith(dir.path(), "taken.tmp.").empty());
    EXPECT_TRUE(fs::is_directory(path + "/inside"));
}

TEST(AtomicFile, WriterThatCreatesNothingIsAnError)
{
    TempDir dir;
    const std::string path = dir.file("never");
    const std::string msg =
        ioErrorMessage([&] { writeFileAtomically(path, [](const std::string&) {}); });
    EXPECT_EQ(msg.rfind(path + ": could not write (", 0), 0u) << msg;
    EXPECT_FALSE(fs::exists(path));
}

TEST(VdbCache, WriteUnderAFileOrAMissingFolderNamesThePath)
{
    TempDir dir;
    TestFrame frame;
    writeText(dir.file("somefile"), "x");
    // Permissions are moot as root, so the unwritable places are a path through a regular file and
    // a folder that does not exist.
    for (const std::string& path : {dir.file("somefile/sub/x.vdb"), dir.file("missing/x.vdb")}) {
        const std::string msg = ioErrorMessage([&] {
            writeFrameVdb(path, frame.fields, false, Compression::Blosc);
        });
        EXPECT_EQ(msg.rfind(path + ": could not write (", 0), 0u) << msg;
    }
    EXPECT_EQ(readBytes(dir.file("somefile")), "x");
}

TEST(VdbCache, RejectedFrameLeavesThePreviousCacheIntact)
{
    TempDir dir;
    TestFrame frame;
    const std::string path = dir.file("frame.vdb");
    writeFrameVdb(path, frame.fields, false, Compression::Zip);
    const std::string before = readBytes(path);

    Array3f wrongShape(3, 3, 3);
    FrameFields bad = frame.fields;
    bad.scalars.push_back({"flame", &wrongShape, 0.f, 0.f});
    EXPECT_EQ(ioErrorMessage([&] { writeFrameVdb(path, bad, false, Compression::Zip); }),
              path + ": field 'flame' is 3 x 3 x 3 cells, the frame grid is 12 x 10 x 8.");

    FrameFields reserved = frame.fields;
    reserved.stringMeta["name"] = "plume";  // would overwrite each grid's own name
    EXPECT_EQ(ioErrorMessage([&] { writeFrameVdb(path, reserved, false, Compression::Zip); }),
              path + ": metadata key 'name' is reserved by OpenVDB grid metadata.");

    FrameFields twice = frame.fields;
    twice.scalars.push_back(twice.scalars[0]);
    EXPECT_EQ(ioErrorMessage([&] { writeFrameVdb(path, twice, false, Compression::Zip); }),
              path + ": two fields are both named 'density'.");

    EXPECT_EQ(readBytes(path), before);
    EXPECT_TRUE(filesStartingWith(dir.path(), "frame.vdb.tmp.").empty());
}

// A full disk: the temporary is made a link to /dev/full, where every write fails with ENOSPC.
// OpenVDB's own File::write would not notice; the cache writer must, and keep the old frame.
TEST(VdbCache, FullDiskIsAnErrorAndKeepsThePreviousCache)
{
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
    TempDir dir;
    TestFrame frame;
    const std::string path = dir.file("frame.vdb");
    writeFrameVdb(path, frame.fields, false, Compression::None);
    const std::string before = readBytes(path);

    const std::string tmp = path + ".tmp." + std::to_string(long(::getpid()));
    fs::create_symlink("/dev/full", tmp);
    const std::string msg =
        ioErrorMessage([&] { writeFrameVdb(path, frame.fields, false, Compression::None); });
    EXPECT_EQ(msg, path + ": could not write (" + tmp + ": write failed (" +
                       std::strerror(ENOSPC) + "))");
    EXPECT_EQ(readBytes(path), before);
    EXPECT_FALSE(fs::exists(fs::symlink_status(tmp)));
}

// --- reading errors ---------------------------------------------------------------------------

TEST(VdbCache, ReadErrorsNameTheFileAndTheGrid)
{
    TempDir dir;
    TestFrame frame;
    const std::string path = dir.file("frame.vdb");
    writeFrameVdb(path, frame.fields, false, Compression::Blosc);

    const std::string missing = dir.file("nope.vdb");
    std::string msg = ioErrorMessage([&] { listVdbGrids(missing); });
    EXPECT_EQ(msg.rfind(missing + ": could not read as an OpenVDB file (", 0), 0u) << msg;

    const std::string text = dir.file("text.vdb");
    writeText(text, "this is not a VDB file, just some text long enough to hold a header\n");
    msg = ioErrorMessage([&] { readVdbMetadata(text); });
    EXPECT_EQ(msg.rfind(text + ": truncated or damaged VDB file (", 0), 0u) << msg;

    // A stored length past the file's end is refused before OpenVDB allocates it (a fuzzed cache
    // once made it allocate 1.9 GB for a grid type's name): the grid table's type string and a
    // string metadata value of the grid, each set to 2^31 - 1 bytes.
    const std::string bytes = readBytes(path);
    const size_t type = bytes.find(std::string("\x10\0\0\0Tree_float_5_4_3", 20));
    ASSERT_NE(std::string::npos, type);
    std::string damaged = bytes;
    damaged.replace(type, 4, std::string("\xff\xff\xff\x7f", 4));
    const std::string bad = dir.file("bad.vdb");
    writeText(bad, damaged);
    EXPECT_EQ(bad + ": damaged VDB file: grid table entry 0's grid type is 2147483647 bytes long at byte " +
                  std::to_string(type + 4) + ", past the file's end at byte " + std::to_string(bytes.size()),
              ioErrorMessage([&] { readVdbMetadata(bad); }));
    const size_t value = bytes.find(std::string("\x06\0\0\0string", 10), type);
    ASSERT_NE(std::string::npos, value) << "a string metadata entry of the first grid";
    damaged = bytes;
    damaged.replace(value + 10, 4, std::string("\xff\xff\xff\x7f", 4));
    const std::string badMeta = dir.file("bad_meta.vdb");
    writeText(badMeta, damaged);
    msg = ioErrorMessage([&] { readVdbMetadata(badMeta); });
    EXPECT_EQ(msg.rfind(badMeta + ": damaged VDB file: grid '", 0), 0u) << msg;
    EXPECT_NE(std::string::npos, msg.find("'s metadata, entry ")) << msg;
    EXPECT_NE(std::string::npos, msg.find("'s value is 2147483647 bytes long at byte " + std::to_string(value + 14)))
        << msg;

    EXPECT_EQ(ioErrorMessage([&] { readVdbFloatGrid(path, "smoke", frame.grid); }),
              path + ": no grid named 'smoke'.");
    EXPECT_EQ(ioErrorMessage([&] { readVdbFloatGrid(path, "vel", frame.grid); }),
              path + ": grid 'vel' holds vec3s values, not float.");

    GridSpec shifted = frame.grid;
    shifted.origin.x += frame.grid.dx;
    msg = ioErrorMessage([&] { readVdbFloatGrid(path, "density", shifted); });
    EXPECT_EQ(msg.rfind(path + ": grid 'density' has voxel size ", 0), 0u) << msg;
}

// Each size a tree stores is checked before OpenVDB reads it (solver/io/vdb_tree_check.h): a
// fuzzed cache once had a leaf block of 10^17 bytes, which OpenVDB allocates before its read.
TEST(VdbCache, DamagedTreeSizesAreRefusedBeforeOpenVdbReadsThem)
{
    TempDir dir;
    TestFrame frame;
    const std::string path = dir.file("frame.vdb");
    writeFrameVdb(path, frame.fields, false, Compression::Blosc);
    EXPECT_NO_THROW(readVdbFloatGrid(path, "density", frame.grid));
    const std::string bytes = readBytes(path);
    const std::string size = std::to_string(bytes.size());
    const std::vector<size_t> blocks = test::bloscBlockOffsets(bytes);
    ASSERT_FALSE(blocks.empty());
    const size_t at = blocks.front();  // the first leaf's values of the first grid
    int64_t n = 0;
    uint32_t holds = 0;  // the uncompressed bytes blosc's header states
    std::memcpy(&n, bytes.data() + at, 8);
    std::memcpy(&holds, bytes.data() + at + 12, 4);
    int copies = 0;
    auto damaged = [&](size_t offset, const void* with, size_t length) {
        std::string b = bytes;
        b.replace(offset, length, static_cast<const char*>(with), length);
        const std::string out = dir.file("damaged" + std::to_string(copies++) + ".vdb");
        writeText(out, b);
        return out;
    };
    auto refusal = [&](const std::string& file) {
        return ioErrorMessage([&] { readVdbFloatGrid(file, "density", frame.grid); });
    };
    const std::string leaf = ": damaged VDB file: grid 'density': ";

    const int64_t huge = 100000000000000000;
    std::string bad = damaged(at, &huge, 8);
    EXPECT_EQ(bad + leaf + "a blosc block of leaf 0's values is " + std::to_string(huge) + " bytes long at byte " +
                  std::to_string(at + 8) + ", past the file's end at byte " + size,
              refusal(bad));

    // blosc reads as far as its header says: a header claiming one byte more than its block.
    const uint32_t more = uint32_t(n + 1);
    bad = damaged(at + 8 + 12, &more, 4);
    EXPECT_EQ(bad + leaf + "the blosc block of leaf 0's values at byte " + std::to_string(at) + " says it holds " +
                  std::to_string(more) + " bytes for " + std::to_string(holds) + ", but it is " + std::to_string(n) +
                  " bytes for " + std::to_string(holds),
              refusal(bad));

    // A block stored uncompressed is read into the leaf's own buffer: 7 bytes is not its size.
    const int64_t plain = -7;
    bad = damaged(at, &plain, 8);
    EXPECT_EQ(bad + leaf + "leaf 0's values are stored uncompressed in 7 bytes at byte " + std::to_string(at) +
                  ", but the node holds " + std::to_string(holds),
              refusal(bad));

    const uint32_t version = 221;
    bad = damaged(8, &version, 4);
    EXPECT_EQ(bad + ": VDB file format version 221 is older than the 222 stoke reads; save it again with a current "
                    "OpenVDB",
              refusal(bad));

    // The delayed-load record's leaf count sizes two arrays OpenVDB allocates.
    const size_t record = bytes.find(std::string("\x0d\0\0\0__delayedload", 17));
    ASSERT_NE(std::string::npos, record);
    const uint32_t leaves = 0x7fffffff;
    bad = damaged(record + 17 + 4, &leaves, 4);
    const std::string msg = refusal(bad);
    EXPECT_EQ(0u, msg.rfind(bad + ": damaged VDB file: grid 'density''s metadata, entry ", 0)) << msg;
    EXPECT_NE(std::string::npos, msg.find("'s value counts 2147483647 leaves, more than a file of " + size +
                                          " bytes holds"))
        << msg;
}

// output.up_axis "z" (solver/core/up_axis.h): the transform takes the solver's +Y to +Z, the
// velocities turn with it, and the file and its grids say "up_axis" "z".
TEST(VdbCache, AZUpCacheTurnsItsTransformAndVelocities)
{
    TempDir dir;
    TestFrame frame;
    frame.fields.zUp = true;
    const std::string path = dir.file("zup.vdb");
    writeFrameVdb(path, frame.fields, false, Compression::Blosc);
    EXPECT_EQ("z", readVdbMetadata(path).at("up_axis"));
    const openvdb::GridBase::Ptr density = readGridDirectly(path, "density");
    EXPECT_EQ("z", density->metaValue<std::string>("up_axis"));
    const double dx = frame.grid.dx;
    const openvdb::Vec3d o = density->indexToWorld(openvdb::Vec3d(0, 0, 0));
    const Vec3 c0 = toZUp(frame.grid.cellCentreWorld(0, 0, 0));
    EXPECT_NEAR(c0.x, o.x(), 1e-6);
    EXPECT_NEAR(c0.y, o.y(), 1e-6);
    EXPECT_NEAR(c0.z, o.z(), 1e-6);
    const openvdb::Vec3d up = density->indexToWorld(openvdb::Vec3d(0, 1, 0)) - o;  // the solver's +Y
    const openvdb::Vec3d depth = density->indexToWorld(openvdb::Vec3d(0, 0, 1)) - o;
    EXPECT_NEAR(0.0, (up - openvdb::Vec3d(0, 0, dx)).length(), 1e-12);
    EXPECT_NEAR(0.0, (depth - openvdb::Vec3d(0, -dx, 0)).length(), 1e-12);
    const openvdb::Vec3SGrid::Ptr vel = openvdb::gridPtrCast<openvdb::Vec3SGrid>(readGridDirectly(path, "vel"));
    ASSERT_TRUE(vel);
    const Vec3 v = frame.vel(6, 4, 3), t = toZUp(v);
    const openvdb::Vec3s stored = vel->tree().getValue(openvdb::Coord(6, 4, 3));
    ASSERT_GT(length(v), 0.f);
    EXPECT_EQ(t.x, stored.x());
    EXPECT_EQ(t.y, stored.y());
    EXPECT_EQ(t.z, stored.z());
    // A Y-up frame says so too.
    frame.fields.zUp = false;
    writeFrameVdb(path, frame.fields, false, Compression::Blosc);
    EXPECT_EQ("y", readVdbMetadata(path).at("up_axis"));
}

// --- interoperability -------------------------------------------------------------------------

TEST(VdbCache, VdbPrintListsTheGrids)
{
    if (std::system("command -v vdb_print >/dev/null 2>&1") != 0) {
        GTEST_SKIP() << "vdb_print is not installed";
    }
    TempDir dir;
    TestFrame frame;
    const std::string path = dir.file("frame.vdb");
    writeFrameVdb(path, frame.fields, true, Compression::Blosc);

    FILE* pipe = ::popen(("vdb_print -l '" + path + "' 2>&1").c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string output;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) output.append(buf, n);
    const int status = ::pclose(pipe);
    ASSERT_TRUE(WIFEXITED(status)) << output;
    EXPECT_EQ(WEXITSTATUS(status), 0) << output;
    EXPECT_NE(output.find("density"), std::string::npos) << output;
    EXPECT_NE(output.find("temperature"), std::string::npos) << output;
    EXPECT_NE(output.find("vel"), std::string::npos) << output;
}

}  // namespace
}  // namespace stoke
