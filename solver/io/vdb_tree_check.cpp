#include "solver/io/vdb_tree_check.h"

#include <algorithm>
#include <array>
#include <bitset>
#include <cstring>
#include <istream>
#include <utility>
#include <vector>

#include <openvdb/io/Compression.h>

namespace stoke {
namespace {

namespace vio = openvdb::io;

// blosc 1.x's chunk header: 16 bytes, the uncompressed size at byte 4 and the chunk's whole
// compressed size (header included) at byte 12.
constexpr int64_t kBloscHeader = 16;

// Node sizes of a 5-4-3 tree: values per node and the bytes of one of its masks.
constexpr uint32_t kLeafValues = 512, kLeafMask = 64;
constexpr uint32_t kLowerValues = 4096, kLowerMask = 512;
constexpr uint32_t kUpperValues = 32768, kUpperMask = 4096;

class TreeWalker {
public:
    TreeWalker(std::istream& is, int64_t size, uint32_t compression, const VdbTreeValues& values,
               const std::string& what)
        : mIs(is), mSize(size), mCompression(compression), mValues(values), mWhat(what)
    {
    }

    void walk()
    {
        // Tree::readTopology: a buffer count, then the root.
        read<int32_t>("the tree's buffer count");
        skip(mValues.valueBytes, "the root's background");
        const uint32_t tiles = read<uint32_t>("the root's tile count");
        const uint32_t children = read<uint32_t>("the root's child count");
        if (tiles == 0 && children == 0) return;  // RootNode reads nothing more, nor any buffer
        // A tile: its origin, its value and its active flag.
        skip(uint64_t(tiles) * (3 * sizeof(int32_t) + mValues.valueBytes + 1), "the root's tiles");
        std::vector<std::pair<std::array<int32_t, 3>, std::vector<uint16_t>>> roots;
        // Each child reads at least its masks, so a damaged count ends at the file's end.
        for (uint32_t n = 0; n < children; ++n) {
            std::array<int32_t, 3> origin{};
            for (int32_t& c : origin) c = read<int32_t>("a root child's origin");
            roots.emplace_back(origin, std::vector<uint16_t>());
            upperTopology(roots.back().second);
        }
        if (mValues.leaves == VdbTreeValues::Leaves::Unchecked) return;
        // RootNode keeps its children in a map ordered by origin and reads their buffers in that
        // order; a repeated origin would drop (and leak) a child OpenVDB has already read.
        std::stable_sort(roots.begin(), roots.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
        for (size_t n = 1; n < roots.size(); ++n)
            if (roots[n].first == roots[n - 1].first)
                throw VdbDamage(mWhat + " has two root children at (" + std::to_string(roots[n].first[0]) + ", " +
                                std::to_string(roots[n].first[1]) + ", " + std::to_string(roots[n].first[2]) +
                                ")");
        for (const auto& root : roots)
            for (uint16_t active : root.second) leafBuffer(active);
    }

private:
    std::istream& mIs;
    int64_t mSize;
    uint32_t mCompression;
    VdbTreeValues mValues;
    std::string mWhat;
    uint64_t mLeaf = 0, mNode = 0;  // counters for messages

    int64_t position() { return int64_t(mIs.tellg()); }
    template <typename T>
    T read(const char* what)
    {
        T v{};
        mIs.read(reinterpret_cast<char*>(&v), sizeof v);
        if (!mIs) throw std::runtime_error(mWhat + ": " + what + " ends early");
        return v;
    }
    void skip(uint64_t bytes, const std::string& what)
    {
        const int64_t at = position();
        if (at < 0 || at > mSize || uint64_t(mSize - at) < bytes)
            throw VdbDamage(mWhat + ": " + what + " is " + std::to_string(bytes) + " bytes long at byte " +
                            std::to_string(at) + ", past the file's end at byte " + std::to_string(mSize));
        mIs.seekg(std::streamoff(bytes), std::ios_base::cur);
    }
    // A node mask of `bytes` bytes; returns how many of its bits are on.
    uint32_t mask(uint32_t bytes, const char* what)
    {
        std::array<uint64_t, kUpperMask / 8> words{};
        mIs.read(reinterpret_cast<char*>(words.data()), bytes);
        if (!mIs) throw std::runtime_error(mWhat + ": " + what + " ends early");
        uint32_t on = 0;
        for (uint32_t w = 0; w < bytes / 8; ++w) on += uint32_t(std::bitset<64>(words[w]).count());
        return on;
    }

    // InternalNode<.., 5>::readTopology: child and value masks, the tile values, then the children.
    void upperTopology(std::vector<uint16_t>& leaves)
    {
        const uint32_t children = mask(kUpperMask, "an upper node's child mask");
        const uint32_t active = mask(kUpperMask, "an upper node's value mask");
        values(kUpperValues, kUpperMask, active, "upper node " + std::to_string(mNode++) + "'s tile values");
        for (uint32_t n = 0; n < children; ++n) lowerTopology(leaves);
    }
    void lowerTopology(std::vector<uint16_t>& leaves)
    {
        const uint32_t children = mask(kLowerMask, "a lower node's child mask");
        const uint32_t active = mask(kLowerMask, "a lower node's value mask");
        values(kLowerValues, kLowerMask, active, "lower node " + std::to_string(mNode++) + "'s tile values");
        // LeafNode::readTopology: its value mask (the count sizes its buffer below).
        for (uint32_t n = 0; n < children; ++n) leaves.push_back(uint16_t(mask(kLeafMask, "a leaf's value mask")));
    }
    // LeafNode::readBuffers (file version 222 on): the value mask again (seeked past: io::File's
    // stream is seekable, so the topology's mask counts the values), then the values.
    void leafBuffer(uint16_t active)
    {
        const std::string what = "leaf " + std::to_string(mLeaf++) + "'s values";
        if (mValues.leaves == VdbTreeValues::Leaves::Bool) {
            skip(2 * kLeafMask + 3 * sizeof(int32_t), what);  // value mask, origin, mask of values
            return;
        }
        skip(kLeafMask, what);
        values(kLeafValues, kLeafMask, active, what);
    }

    // io::readCompressedValues' layout for a node of `count` values whose masks take `maskBytes`.
    void values(uint32_t count, uint32_t maskBytes, uint32_t active, const std::string& what)
    {
        const int8_t meta = read<int8_t>("a node's compression metadata");
        if (meta == vio::NO_MASK_AND_ONE_INACTIVE_VAL || meta == vio::MASK_AND_ONE_INACTIVE_VAL ||
            meta == vio::MASK_AND_TWO_INACTIVE_VALS)
            skip(mValues.valueBytes * (meta == vio::MASK_AND_TWO_INACTIVE_VALS ? 2 : 1), what);
        if (meta == vio::MASK_AND_NO_INACTIVE_VALS || meta == vio::MASK_AND_ONE_INACTIVE_VAL ||
            meta == vio::MASK_AND_TWO_INACTIVE_VALS)
            skip(maskBytes, what);  // the selection mask
        const bool onlyActive = (mCompression & vio::COMPRESS_ACTIVE_MASK) && meta != vio::NO_MASK_AND_ALL_VALS;
        const uint32_t stored = onlyActive ? active : count;
        // HalfReader reads nothing at all for no values.
        if (stored == 0 && mValues.storedBytes != mValues.valueBytes) return;
        block(uint64_t(stored) * mValues.storedBytes, what);
    }

    // io::readData: blosc or zip blocks carry a 64-bit byte count (negative: stored uncompressed),
    // plain ones are just the bytes.
    void block(uint64_t bytes, const std::string& what)
    {
        if (!(mCompression & (vio::COMPRESS_BLOSC | vio::COMPRESS_ZIP))) {
            skip(bytes, what);
            return;
        }
        const char* kind = (mCompression & vio::COMPRESS_BLOSC) ? "blosc" : "zip";
        const int64_t at = position();
        const int64_t n = read<int64_t>("a block's byte count");
        if (n <= 0) {
            // Read into the node's own buffer: any other size overruns it or leaves it short.
            const uint64_t plain = uint64_t(0) - uint64_t(n);  // -n, defined for INT64_MIN too
            if (plain != bytes)
                throw VdbDamage(mWhat + ": " + what + " are stored uncompressed in " + std::to_string(plain) +
                                " bytes at byte " + std::to_string(at) + ", but the node holds " +
                                std::to_string(bytes));
            skip(plain, what);
            return;
        }
        skip(uint64_t(n), std::string("a ") + kind + " block of " + what);
        if (!(mCompression & vio::COMPRESS_BLOSC)) return;  // zlib is told the block's size
        // blosc is not: it reads as far as its header says, and decompresses what the header says.
        uint32_t header[4] = {};
        mIs.seekg(at + 8);
        if (n < kBloscHeader || !mIs.read(reinterpret_cast<char*>(header), sizeof header))
            throw VdbDamage(mWhat + ": the blosc block of " + what + " at byte " + std::to_string(at) + " is " +
                            std::to_string(n) + " bytes, shorter than blosc's header");
        if (header[3] > uint64_t(n) || header[1] != bytes)
            throw VdbDamage(mWhat + ": the blosc block of " + what + " at byte " + std::to_string(at) +
                            " says it holds " + std::to_string(header[3]) + " bytes for " +
                            std::to_string(header[1]) + ", but it is " + std::to_string(n) + " bytes for " +
                            std::to_string(bytes));
        mIs.seekg(at + 8 + n);
    }
};

}  // namespace

std::optional<VdbTreeValues> vdbTreeValues(const std::string& treeType, bool savedAsHalf)
{
    struct Known {
        const char* type;
        size_t bytes;
        size_t halfBytes;  // 0: not a real type (never saved as half)
        VdbTreeValues::Leaves leaves;
    };
    using L = VdbTreeValues::Leaves;
    // RealToHalf: float and double to half, vec3s and vec3d to vec3 of halves.
    static const Known kKnown[] = {
        {"float", 4, 2, L::Values},       {"double", 8, 2, L::Values},      {"int32", 4, 0, L::Values},
        {"int64", 8, 0, L::Values},       {"vec3s", 12, 6, L::Values},      {"vec3d", 24, 6, L::Values},
        {"vec3i", 12, 0, L::Values},      {"bool", 1, 0, L::Bool},          {"ptdataidx32", 4, 0, L::Unchecked},
    };
    for (const Known& k : kKnown) {
        if (treeType != std::string("Tree_") + k.type + "_5_4_3") continue;
        VdbTreeValues v;
        v.valueBytes = k.bytes;
        v.storedBytes = (savedAsHalf && k.halfBytes) ? k.halfBytes : k.bytes;
        v.leaves = k.leaves;
        return v;
    }
    return std::nullopt;
}

void checkVdbTree(std::istream& is, int64_t fileSize, uint32_t compression, const VdbTreeValues& values,
                  const std::string& what)
{
    TreeWalker(is, fileSize, compression, values, what).walk();
}

}  // namespace stoke
