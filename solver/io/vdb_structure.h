// A VDB file's structure checked before OpenVDB reads it. OpenVDB trusts the lengths a file
// stores: a damaged name or metadata length makes it allocate that many bytes (up to 4 GB) before
// the short read fails, and a file cut inside its last grid opens and reads its earlier grids
// without complaint (io::File reads a grid's descriptor at the end of the grid before it). This
// walks the header, the file's metadata, the grid table and each grid's metadata and transform
// type the way OpenVDB's readers do, and refuses a length that runs past the end of the file.
#pragma once

#include <string>

namespace stoke {

// Throws IoError naming the file: empty, truncated (with the grid and where it should end), or a
// length beyond the file's end (with what holds it).
void checkVdbStructure(const std::string& path);

// An exception's text cut to one short printable line (a damaged file's bytes can end up in it).
std::string printableMessage(const std::string& text);

}  // namespace stoke
