// Internal: reading the text formats (OBJ, OFF, ASCII PLY and STL) in one pass over the file's bytes. Every
// number is parsed with its type's rules where it is read: a coordinate is a decimal number (a word, or a hex
// float such as 0x1p0, is not one: InputCorrupt), a count or an index a whole number in its range (4.5 is
// not one), and a reader never converts a value it has not bounded.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "libbake/error.h"

namespace libbake::detail {

// A text file's lines from its bytes in memory; a UTF-8 byte-order mark at the start is skipped (one before
// the first OBJ "v" dropped that vertex and shifted every index).
class LineReader {
  public:
    explicit LineReader(const std::string& bytes, size_t start = 0);
    // The next line without its end ("\n", "\r\n"); false at the end of the file.
    bool next(std::string_view& line);
    size_t lineNumber() const { return line_; }  // of the line `next` returned last, from 1
    size_t offset() const { return at_; }         // where the next line starts

  private:
    const std::string& bytes_;
    size_t at_ = 0, line_ = 0;
};

// The words of a line (spaces, tabs, \r, \v, \f between them); a comment from `comment` on is cut ('\0':
// no comments).
void splitWords(std::string_view line, char comment, std::vector<std::string_view>& words);

enum class Number { Ok, NotANumber, NotFinite };
// A decimal number in full double precision, whatever the locale: optional sign, digits, point, exponent.
// "inf", "nan" and values beyond a double are NotFinite (a geometry error); anything else that is not a
// whole decimal number is NotANumber (a corrupt file).
Number parseDecimal(std::string_view word, double& value);

// The reader's error helpers: "FILE: line N: why" as InputCorrupt, or BadGeometry.
struct TextErrors {
    std::string path;
    std::string prefix;  // before every corrupt-file message: "corrupt obj: "
    [[noreturn]] void corrupt(size_t line, const std::string& why) const;
    [[noreturn]] void geometry(const std::string& why) const;
    // A decimal number, or the error naming it (`what`: "vertex 3", "face 2's colour").
    double number(std::string_view word, size_t line, const std::string& what) const;
    // A finite number (what a coordinate or a colour must be): NotFinite is BadGeometry.
    double finite(std::string_view word, size_t line, const std::string& what) const;
    // A whole number from lo to hi (a count, an index).
    int64_t whole(std::string_view word, size_t line, int64_t lo, int64_t hi, const std::string& what) const;
};

// A whole number from lo to hi held in a double (a binary PLY list count or index of a float type): false
// for 4.5, NaN or out of range, never a conversion that is not defined.
bool wholeValue(double v, int64_t lo, int64_t hi, int64_t& out);

}  // namespace libbake::detail
