// A VDB grid's tree checked against the file before OpenVDB reads it. OpenVDB trusts the sizes a
// tree stores: a compressed block's 64-bit byte count is allocated before the read that would fail
// (a damaged count of 10^17 bytes is an abort under AddressSanitizer, a bad_alloc otherwise), an
// uncompressed block is read into a buffer sized by the node, and blosc decompresses a block by the
// size its own header states. This walks the layout OpenVDB's Tree, RootNode, InternalNode and
// LeafNode read (topology, then the leaves' value buffers, in the order RootNode::readBuffers
// visits them) and refuses any size that runs past the file or disagrees with what holds it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>

namespace stoke {

// A stored size that runs past the file's end or contradicts its node; what() says where.
struct VdbDamage : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// What the walk knows of a tree type's values.
struct VdbTreeValues {
    size_t valueBytes = 0;   // one value as the nodes hold it (tiles, inactive values)
    size_t storedBytes = 0;  // one value in a block (a half per component when saved as half)
    enum class Leaves {
        Values,     // LeafNode<T>: a mask, then a block of values
        Bool,       // LeafNode<bool>: two masks
        Unchecked,  // point leaves: their attribute streams are OpenVDB's to check
    } leaves = Leaves::Values;
};

// The layout of a 5-4-3 tree type ("Tree_float_5_4_3", ...), or nothing for a type the walk does
// not know (which OpenVDB then reads unchecked).
std::optional<VdbTreeValues> vdbTreeValues(const std::string& treeType, bool savedAsHalf);

// Walks one grid's tree from the stream's position (just past its transform) and leaves the
// stream after it; `compression` is the grid's flags (io::COMPRESS_*), `what` names the grid.
// Throws VdbDamage (a size that disagrees), or std::runtime_error (the stream ended).
void checkVdbTree(std::istream& is, int64_t fileSize, uint32_t compression, const VdbTreeValues& values,
                  const std::string& what);

}  // namespace stoke
