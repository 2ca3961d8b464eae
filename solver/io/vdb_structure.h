// A VDB file's structure checked before OpenVDB reads it. OpenVDB trusts the lengths a file
// stores: a damaged name or metadata length makes it allocate that many bytes (up to 4 GB) before
// the short read fails, and a file cut inside its last grid opens and reads its earlier grids
// without complaint (io::File reads a grid's descriptor at the end of the grid before it). This
// walks the header, the file's metadata, the grid table and each grid's metadata and transform
// the way OpenVDB's readers do, then each grid's tree (solver/io/vdb_tree_check.h), and refuses a
// length that runs past the end of the file or disagrees with what holds it.
#pragma once

#include <string>

namespace stoke {

// Throws IoError naming the file: empty, older than format 222, truncated (with the grid and where
// it should end), or a stored size beyond the file's end or at odds with its node (with what holds
// it).
void checkVdbStructure(const std::string& path);

// An exception's text cut to one short printable line (a damaged file's bytes can end up in it).
std::string printableMessage(const std::string& text);

}  // namespace stoke
