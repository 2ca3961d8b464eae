#include "solver/io/vdb_structure.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <utility>

#include <openvdb/io/Archive.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/io.h>
#include <openvdb/openvdb.h>

#include "solver/core/errors.h"
#include "solver/io/openvdb_init.h"
#include "solver/io/vdb_tree_check.h"

namespace stoke {
namespace {

// A file older than the layouts checked here; what() says which version.
struct OldFormat : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// The metadata types whose value OpenVDB reads as its own size whatever the stored byte count says
// (TypedMetadata<T> of a fixed-size T); the others (strings, the delayed-load record, unknown
// types) read the count.
bool fixedSize(const std::string& type)
{
    static const char* kTypes[] = {"bool",  "int32", "int64", "float", "double", "vec2i", "vec2s", "vec2d",
                                   "vec3i", "vec3s", "vec3d", "vec4i", "vec4s", "vec4d", "mat4s", "mat4d"};
    for (const char* t : kTypes)
        if (type == t) return openvdb::Metadata::isRegisteredType(type);
    return false;
}

class StructureReader : public openvdb::io::Archive {
public:
    StructureReader(std::istream& is, int64_t fileSize) : mIs(is), mSize(fileSize) {}

    // The name and end offset of the grid that ends last (empty name: the file has no offsets).
    std::pair<std::string, int64_t> walk()
    {
        readHeader(mIs);
        // Older files keep their compression in the header and lay leaves out differently; OpenVDB
        // 2.0 (2013) wrote 222 already, Blender and Houdini write 224. (A version left unread
        // keeps its default, the current one.)
        if (fileVersion() < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
            throw OldFormat("VDB file format version " + std::to_string(fileVersion()) +
                            " is older than the 222 stoke reads; save it again with a current OpenVDB");
        if (!mIs) throw std::runtime_error("the header ends early");
        if (!inputHasGridOffsets()) return {"", 0};
        // Tag the stream with the versions and compression just read, as io::File::open does;
        // the layouts below depend on them.
        auto streamMeta = std::make_shared<openvdb::io::StreamMetadata>();
        streamMeta->setSeekable(true);
        openvdb::io::setStreamMetadataPtr(mIs, streamMeta, /*transfer=*/false);
        setFormatVersion(mIs);
        setLibraryVersion(mIs);
        setDataCompression(mIs);
        skipMetaMap("the file's metadata");
        std::pair<std::string, int64_t> last{"", 0};
        const int32_t count = readGridCount(mIs);
        if (!mIs) throw std::runtime_error("the file's metadata ends early");
        for (int32_t n = 0; n < count; ++n) {
            const std::string entry = "grid table entry " + std::to_string(n);
            checkDescriptorStrings(entry);
            openvdb::io::GridDescriptor gd;
            gd.read(mIs);
            if (!mIs) throw std::runtime_error("the grid table ends early");
            if (gd.getEndPos() >= last.second) last = {gd.gridName(), gd.getEndPos()};
            if (gd.getEndPos() > mSize) return {gd.gridName(), gd.getEndPos()};
            checkGrid(gd, "grid '" + printableMessage(gd.gridName()) + "'");
            gd.seekToEnd(mIs);
        }
        return last;
    }

private:
    std::istream& mIs;
    int64_t mSize;

    int64_t position() { return int64_t(mIs.tellg()); }
    uint32_t readLength(const std::string& what)
    {
        uint32_t n = 0;
        mIs.read(reinterpret_cast<char*>(&n), sizeof n);
        if (!mIs) throw std::runtime_error(what + " ends early");
        return n;
    }
    // Past `bytes` bytes that `what` says follow, refusing them if they run past the end.
    void skip(uint64_t bytes, const std::string& what)
    {
        const int64_t at = position();
        if (at < 0 || at > mSize || uint64_t(mSize - at) < bytes)
            throw VdbDamage(what + " is " + std::to_string(bytes) + " bytes long at byte " + std::to_string(at) +
                            ", past the file's end at byte " + std::to_string(mSize));
        mIs.seekg(std::streamoff(bytes), std::ios_base::cur);
    }
    // A string as openvdb::readString stores it: a 32-bit length, then the bytes. Returns them
    // when `keep` (short ones only: types).
    std::string skipString(const std::string& what, bool keep = false)
    {
        const uint32_t n = readLength(what);
        if (!keep || n > 256) {
            skip(n, what);
            return {};
        }
        skip(n, what);
        mIs.seekg(-std::streamoff(n), std::ios_base::cur);
        std::string s(n, '\0');
        mIs.read(s.data(), n);
        return s;
    }
    // MetaMap::readMeta's layout: a count, then per entry its name, its type and its value as
    // Metadata::read stores it (a 32-bit byte count, then the value: a registered fixed-size type
    // reads its own size, a string or an unknown type the count).
    void skipMetaMap(const std::string& what)
    {
        const uint32_t count = readLength(what);
        for (uint32_t n = 0; n < count; ++n) {
            const std::string entry = what + ", entry " + std::to_string(n);
            skipString(entry + "'s name");
            const std::string type = skipString(entry + "'s type", /*keep=*/true);
            const uint32_t bytes = readLength(entry + "'s value");
            if (fixedSize(type))
                skip(openvdb::Metadata::createMetadata(type)->size(), entry + "'s value");
            else if (type == openvdb::io::DelayedLoadMetadata::staticTypeName())
                checkDelayedLoad(bytes, entry + "'s value");
            else
                skip(bytes, entry + "'s value");
        }
    }
    // DelayedLoadMetadata::readValue's layout, which ignores the byte count before it: a leaf count,
    // then a mask byte and a block size per leaf, each array blosc-compressed (its byte count, then
    // a blosc chunk) or stored plain (a zero count). OpenVDB sizes both arrays by the leaf count and
    // reserves what the blosc header says the chunk holds.
    void checkDelayedLoad(uint32_t bytes, const std::string& what)
    {
        const int64_t start = position();
        skip(bytes, what);
        if (bytes == 0) return;
        mIs.seekg(start);
        const int64_t end = start + bytes;
        const uint32_t leaves = readLength(what);
        // Every leaf stores at least its 64-byte value mask elsewhere in the file.
        if (uint64_t(leaves) * 64 > uint64_t(mSize))
            throw VdbDamage(what + " counts " + std::to_string(leaves) + " leaves, more than a file of " +
                            std::to_string(mSize) + " bytes holds");
        auto array = [&](uint32_t stored, uint64_t plainBytes, const std::string& which) {
            const int64_t at = position();
            const uint64_t body = stored > 0 ? stored : plainBytes;
            if (at > end || uint64_t(end - at) < body)
                throw VdbDamage(which + " is " + std::to_string(body) + " bytes long at byte " + std::to_string(at) +
                                ", past the value's end at byte " + std::to_string(end));
            if (stored > 0) {
                uint32_t header[4] = {};
                // compression::bloscCompress pads an array shorter than 128 bytes to 128.
                if (stored < sizeof header || !mIs.read(reinterpret_cast<char*>(header), sizeof header) ||
                    (header[1] != plainBytes && !(plainBytes < 128 && header[1] == 128)) || header[3] > stored)
                    throw VdbDamage(which + " at byte " + std::to_string(at) + " is a blosc chunk of " +
                                    std::to_string(stored) + " bytes whose header does not hold " +
                                    std::to_string(plainBytes) + " bytes");
            }
            mIs.seekg(at + int64_t(body));
        };
        array(readLength(what), leaves, what + "'s leaf masks");
        const uint32_t sizes = readLength(what);
        if (sizes != std::numeric_limits<uint32_t>::max())  // that count: no block sizes stored
            array(sizes, uint64_t(leaves) * sizeof(openvdb::io::DelayedLoadMetadata::CompressedSizeType),
                  what + "'s block sizes");
        mIs.seekg(end);
    }
    // GridDescriptor::read's strings: the unique name, the type and (from file version 216) the
    // instance parent's name; then it reads its offsets. Checked, then the stream is put back.
    void checkDescriptorStrings(const std::string& what)
    {
        const int64_t start = position();
        skipString(what + "'s name");
        skipString(what + "'s grid type");
        if (openvdb::io::getFormatVersion(mIs) >= openvdb::OPENVDB_FILE_VERSION_GRID_INSTANCING)
            skipString(what + "'s instance parent");
        mIs.seekg(start);
    }
    // A grid's block as Archive::readGrid reads it: its compression flags, its metadata, its
    // transform (a type name, then that map's fixed-size fields), then (unless it is an instance of
    // another grid's tree) its tree.
    void checkGrid(const openvdb::io::GridDescriptor& gd, const std::string& what)
    {
        const int64_t after = position();
        if (gd.getGridPos() < 0 || gd.getGridPos() > mSize)
            throw VdbDamage(what + " starts at byte " + std::to_string(gd.getGridPos()) +
                            ", past the file's end at byte " + std::to_string(mSize));
        mIs.seekg(gd.getGridPos());
        const uint32_t compression = readLength(what + "'s compression flags");
        skipMetaMap(what + "'s metadata");
        const int64_t transform = position();
        skipString(what + "'s transform type");
        mIs.seekg(transform);
        openvdb::math::Transform().read(mIs);
        if (!mIs) throw std::runtime_error(what + "'s transform ends early");
        if (!gd.isInstance()) {
            if (const auto values = vdbTreeValues(gd.gridType(), gd.saveFloatAsHalf())) {
                checkVdbTree(mIs, mSize, compression, *values, what);
                if (position() > gd.getEndPos())
                    throw VdbDamage(what + "'s tree runs to byte " + std::to_string(position()) +
                                    ", past the grid's end at byte " + std::to_string(gd.getEndPos()));
            }
        }
        mIs.clear();
        mIs.seekg(after);
    }
};

}  // namespace

std::string printableMessage(const std::string& text)
{
    std::string out;
    // Bounded in the input too: a damaged name of a billion blanks collapses to one.
    for (size_t n = 0; n < text.size() && n < 4096; ++n) {
        const char c = text[n];
        if (out.size() >= 200) {
            out += "...";
            break;
        }
        if (c == ' ' && !out.empty() && out.back() == ' ') continue;  // runs of blanks from padding
        out += (c >= 32 && c < 127) ? c : '?';
    }
    if (text.size() > 4096 && out.size() < 200) out += "...";
    return out;
}

void checkVdbStructure(const std::string& path)
{
    initializeOpenVdb();
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size == 0) throw IoError(path + ": empty file (0 bytes), not a VDB file");
    std::ifstream is(path, std::ios::binary);
    if (!is) throw IoError(path + ": cannot open for reading");
    std::pair<std::string, int64_t> last;
    try {
        StructureReader reader(is, ec ? std::numeric_limits<int64_t>::max() : int64_t(size));
        last = reader.walk();
    } catch (const OldFormat& e) {
        throw IoError(path + ": " + e.what());
    } catch (const VdbDamage& e) {
        throw IoError(path + ": damaged VDB file: " + e.what());
    } catch (const std::exception& e) {
        throw IoError(path + ": truncated or damaged VDB file (" + printableMessage(e.what()) + ")");
    }
    if (!ec && int64_t(size) < last.second)
        throw IoError(path + ": truncated VDB file: " + std::to_string(size) + " bytes, but grid '" +
                      printableMessage(last.first) + "' ends at byte " + std::to_string(last.second));
}

}  // namespace stoke
