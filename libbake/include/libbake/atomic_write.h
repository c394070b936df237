// Output that is either complete or absent: every file and folder the tools write goes through here.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace libbake {

// The temporary name beside `path` that a write goes to first: "NAME.tmp-PID.EXT" (the extension kept, so
// writers that pick a format by it still do).
std::filesystem::path temporaryPath(const std::filesystem::path& path);

// Calls write(tmp) to write the file, then renames tmp to `path`; on any failure (an exception from
// `write`, or the rename) the temporary is removed and Error OutputFailed names `path`. Where `path` is a
// device, pipe or socket (/dev/null, /dev/stdout, a FIFO), write(path) writes to it directly: renaming
// over it would replace it with a regular file.
void writeFileAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

// Calls fill(tmp) with a new empty folder beside `dir`, then puts it in place of `dir`: an earlier folder
// there is moved aside first and removed after, so `dir` is replaced whole, never merged into. On failure
// the temporary is removed and the earlier folder restored.
void writeFolderAtomically(const std::string& dir, const std::function<void(const std::filesystem::path& tmp)>& fill);

// Removes what processes that no longer run left beside `parent`: entries named PREFIX PID SUFFIX whose
// process is gone (killed while writing). Writers call it before they write; so may any tool with
// temporaries of its own (bake --screen-size's trial folder). PREFIX ends in ".WORD-" (lower-case letters):
// `parent` is read once per process for such names, so a batch of thousands of writes into one folder is
// not quadratic; a temporary another process leaves after that read is left to the next process.
void removeStaleTemporaries(const std::filesystem::path& parent, const std::string& prefix, const std::string& suffix);

}  // namespace libbake
