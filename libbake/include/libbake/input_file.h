// Opening what a user hands in. Every input file goes through here before a byte of it is read: meshes,
// glTF buffers and images, a mesh sequence's files and list, atlas manifests and images, batch job files,
// environment images. The rules, in one place:
// - the path exists (else InputMissing, or the rules' own code: BadAtlas for an atlas's files);
// - with `inside` set, the file, every symlink resolved, lies inside that folder (a manifest or a layer
//   image linked to /etc/shadow is refused before it is opened);
// - it is a regular file: a FIFO, a device (a link to /dev/zero), a socket or a folder is refused, so no
//   read blocks or runs forever;
// - its size is at most `max_bytes` (TooLarge) and what reading it whole would take fits the memory guard.
// Files are opened with O_NONBLOCK and checked again on the open descriptor (fstat), so a file swapped for a
// FIFO between the check and the open is refused too.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "libbake/error.h"

namespace libbake {

struct InputRules {
    std::string what = "input";   // what the file is, for messages: "mesh", "manifest", "layer image"
    std::string inside;           // non-empty: the folder the resolved file must lie in
    std::string inside_name = "its folder";  // that folder for messages: "the asset's folder", "the atlas folder"
    uint64_t max_bytes = UINT64_MAX;
    ErrorCode code = ErrorCode::InputMissing;  // for a file that is missing, outside, or not a regular file
};

// The checks above without reading; the file's size in bytes.
uint64_t checkInputFile(const std::string& path, const InputRules& rules = {});

// The whole file after the checks (the memory guard included).
std::string readInputFile(const std::string& path, const InputRules& rules = {});

// True when `path`, every symlink resolved, lies inside `folder` (resolved).
bool insideFolder(const std::string& path, const std::string& folder);

// The deepest nesting of [ and { in a JSON text, strings skipped: parsers recurse once per level, so a
// document of 100 000 nested brackets overflows their stack. Error InputCorrupt naming `file` (`code` for
// atlases) when it is deeper than `limit`.
void checkJsonDepth(const std::string& text, const std::string& file, int limit = 512,
                    ErrorCode code = ErrorCode::InputCorrupt);

}  // namespace libbake
