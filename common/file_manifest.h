#pragma once
/**
 * @file
 * A manifest of the files of a folder: a format line, then the size and the
 * CRC-32 of every file, so that a reader can refuse a folder of which any
 * file is missing, short, grown or changed (e.g. a checkpoint hit by a full
 * disk or a flipped byte) before it uses any of them.
 *
 *   cosserat checkpoint format 3
 *   file state.bin 48213 0x9d1a33f0
 *   file mesh 2315 0x0c4f2a81
 */

#include <string>

namespace cosserat
{
/// The name of the manifest inside its folder.
inline constexpr const char* manifest_file = "manifest.txt";

/// Write folder/manifest.txt (atomically) with @p format as its first line
/// and one line per regular file in @p folder (sorted by name, the manifest
/// and temporary "*.tmp" files excepted). Throws OutputError.
void write_manifest(const std::string& folder, const std::string& format);

/// "" if every file that folder/manifest.txt lists is there with its size and
/// checksum and the first line is @p format; otherwise what is wrong, naming
/// the file, e.g. "'run/checkpoint/state.bin' is corrupt: ...".
std::string check_manifest(const std::string& folder, const std::string& format);
} // namespace cosserat
