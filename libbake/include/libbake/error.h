// Errors users see: a code that picks the process exit status, the file concerned, and the reason.
#pragma once

#include <stdexcept>
#include <string>

namespace libbake {

// Exit statuses of the `impostor` command (documented in README.md). 1 is "a check failed".
enum class ErrorCode {
    TargetUnmet = 1,        // a check failed: verify's thresholds, or no bake setting meets bake --target
    Usage = 2,              // bad command line or option value
    InputMissing = 3,       // the input file does not exist or cannot be read
    InputCorrupt = 4,       // the input is truncated, malformed or inconsistent
    UnsupportedFormat = 5,  // a file type or feature we do not read
    BadGeometry = 6,        // no triangles, non-finite coordinates, zero-size bounds
    TooLarge = 7,           // the request would need more memory or texture size than allowed
    OutputFailed = 8,       // the output cannot be written
    BadAtlas = 9,           // an atlas directory that is missing, corrupt, or of an unknown version
    Internal = 10,          // a bug: please report it
    GlUnavailable = 11,     // no OpenGL context could be created (preview, verify)
    Cancelled = 12,         // the caller's progress callback asked to stop (library use; the CLI never does)
    CommandFailed = 13,     // a command the tool runs for the user (verify --draw-command) failed or wrote no pictures
};

inline int exitStatus(ErrorCode code) {
    return int(code);
}

// Text from a file or a command line made safe to print: control characters (a newline in a file name, an
// escape sequence in a clip name), bytes that are not UTF-8 and C1 controls become \xNN, and text longer
// than `max_chars` characters is cut with an ellipsis ("…"), so no input can add a line, forge one or
// drive the terminal, and a 10 MB word is not echoed whole.
std::string printable(const std::string& text, size_t max_chars = 200);
// printable() in single quotes: how messages quote a word read from a file ('2\x08', 'vertex_index').
std::string quotedWord(const std::string& text, size_t max_chars = 40);

// A reason on one line, as every error is printed: a library's multi-line message (OpenImageIO stacks
// libpng's lines under its own) has its lines joined by "; ", trailing newlines dropped.
inline std::string oneLine(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '\r') continue;
        if (c == '\n') {
            if (!out.empty() && !(out.size() >= 2 && out.compare(out.size() - 2, 2, "; ") == 0)) out += "; ";
            continue;
        }
        out += c;
    }
    while (out.size() >= 2 && out.compare(out.size() - 2, 2, "; ") == 0) out.resize(out.size() - 2);
    return out;
}

class Error : public std::runtime_error {
  public:
    // The reason is joined to one line and made printable (at most 2000 characters); the file name is
    // kept as given (file()) and printed made printable (describe()).
    Error(ErrorCode code, std::string file, const std::string& reason)
        : std::runtime_error(printable(oneLine(reason), 2000)), code_(code), file_(std::move(file)) {}
    ErrorCode code() const { return code_; }
    const std::string& file() const { return file_; }
    // "FILE: reason" (or just the reason when no file is concerned).
    std::string describe() const { return file_.empty() ? what() : printable(file_, 300) + ": " + what(); }

  private:
    ErrorCode code_;
    std::string file_;
};

}  // namespace libbake
