// Text made safe to print (error.h): one line, no control characters, valid UTF-8, bounded length.
#include <cstdint>
#include <string>

#include "libbake/error.h"

namespace libbake {

namespace {

void escapeByte(std::string& out, unsigned char c) {
    static const char* hex = "0123456789abcdef";
    out += "\\x";
    out += hex[c >> 4];
    out += hex[c & 15];
}

// The length of the valid UTF-8 sequence at text[i] (2 to 4) and its code point, or 0 when the bytes there
// are not one.
size_t utf8Sequence(const std::string& text, size_t i, uint32_t& cp) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    size_t n = 0;
    if (c >= 0xc2 && c <= 0xdf) n = 2, cp = c & 0x1f;
    else if (c >= 0xe0 && c <= 0xef) n = 3, cp = c & 0x0f;
    else if (c >= 0xf0 && c <= 0xf4) n = 4, cp = c & 0x07;
    else return 0;
    if (i + n > text.size()) return 0;
    for (size_t k = 1; k < n; ++k) {
        const unsigned char d = static_cast<unsigned char>(text[i + k]);
        if ((d & 0xc0) != 0x80) return 0;
        cp = cp << 6 | (d & 0x3f);
    }
    // Overlong forms, surrogates and beyond U+10FFFF are not UTF-8.
    if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff))
        return 0;
    return n;
}

}  // namespace

std::string printable(const std::string& text, size_t max_chars) {
    std::string out;
    size_t chars = 0;
    for (size_t i = 0; i < text.size(); ++chars) {
        if (chars == max_chars) {
            out += "\xe2\x80\xa6";  // …
            break;
        }
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (c < 0x80) {
            if (c < 0x20 || c == 0x7f) escapeByte(out, c);
            else out += char(c);
            ++i;
            continue;
        }
        uint32_t cp = 0;
        const size_t n = utf8Sequence(text, i, cp);
        if (n == 0 || (cp >= 0x80 && cp <= 0x9f)) {  // not UTF-8, or a C1 control (U+009B is CSI)
            const size_t bytes = n ? n : 1;
            for (size_t k = 0; k < bytes; ++k) escapeByte(out, static_cast<unsigned char>(text[i + k]));
            i += bytes;
            continue;
        }
        out.append(text, i, n);
        i += n;
    }
    return out;
}

std::string quotedWord(const std::string& text, size_t max_chars) {
    return "'" + printable(text, max_chars) + "'";
}

}  // namespace libbake
