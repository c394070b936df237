#include "text_scan.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace libbake::detail {

LineReader::LineReader(const std::string& bytes, size_t start) : bytes_(bytes), at_(start) {
    if (at_ == 0 && bytes_.compare(0, 3, "\xef\xbb\xbf") == 0) at_ = 3;
}

bool LineReader::next(std::string_view& line) {
    if (at_ >= bytes_.size()) return false;
    const size_t end = bytes_.find('\n', at_);
    const size_t stop = end == std::string::npos ? bytes_.size() : end;
    line = std::string_view(bytes_).substr(at_, stop - at_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    at_ = end == std::string::npos ? bytes_.size() : end + 1;
    ++line_;
    return true;
}

void splitWords(std::string_view line, char comment, std::vector<std::string_view>& words) {
    words.clear();
    if (comment) line = line.substr(0, line.find(comment));
    auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && space(line[i])) ++i;
        size_t j = i;
        while (j < line.size() && !space(line[j])) ++j;
        if (j > i) words.push_back(line.substr(i, j - i));
        i = j;
    }
}

Number parseDecimal(std::string_view w, double& v) {
    if (!w.empty() && w[0] == '+') w.remove_prefix(1);
    if (w.empty()) return Number::NotANumber;
    // Digits, one point, an exponent: nothing else (from_chars would take "inf" and "nan"; strtod hex too).
    size_t i = w[0] == '-' ? 1 : 0, digits = 0;
    const size_t start = i;
    while (i < w.size() && w[i] >= '0' && w[i] <= '9') ++i, ++digits;
    if (i < w.size() && w[i] == '.') {
        ++i;
        while (i < w.size() && w[i] >= '0' && w[i] <= '9') ++i, ++digits;
    }
    if (digits == 0) {
        // "inf", "-inf", "nan", "infinity" (any case): not finite rather than not a number.
        std::string word(w.substr(start));
        for (char& c : word) c = char(c | 0x20);
        if (word == "inf" || word == "infinity" || word == "nan") return Number::NotFinite;
        return Number::NotANumber;
    }
    if (i < w.size() && (w[i] == 'e' || w[i] == 'E')) {
        ++i;
        if (i < w.size() && (w[i] == '+' || w[i] == '-')) ++i;
        size_t exp_digits = 0;
        while (i < w.size() && w[i] >= '0' && w[i] <= '9') ++i, ++exp_digits;
        if (exp_digits == 0) return Number::NotANumber;
    }
    if (i != w.size()) return Number::NotANumber;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec == std::errc::result_out_of_range) {
        // Beyond a double (1e400): not finite. A denormal's underflow (1e-400) is zero.
        const double approx = std::strtod(std::string(w).c_str(), nullptr);
        if (std::isinf(approx) || std::abs(approx) > 1.0) return Number::NotFinite;
        v = 0.0;
        return Number::Ok;
    }
    if (ec != std::errc() || end != w.data() + w.size()) return Number::NotANumber;
    return Number::Ok;
}

void TextErrors::corrupt(size_t line, const std::string& why) const {
    throw Error(ErrorCode::InputCorrupt, path, prefix + (line ? "line " + std::to_string(line) + ": " : std::string()) + why);
}

void TextErrors::geometry(const std::string& why) const {
    throw Error(ErrorCode::BadGeometry, path, why);
}

double TextErrors::number(std::string_view word, size_t line, const std::string& what) const {
    double v = 0.0;
    const Number n = parseDecimal(word, v);
    if (n == Number::NotANumber) corrupt(line, what + ": " + quotedWord(std::string(word)) + " is not a decimal number");
    if (n == Number::NotFinite) return std::numeric_limits<double>::infinity();
    return v;
}

double TextErrors::finite(std::string_view word, size_t line, const std::string& what) const {
    const double v = number(word, line, what);
    if (!std::isfinite(v))
        geometry("line " + std::to_string(line) + ": " + what + " is not finite (" + quotedWord(std::string(word)) +
                 ": NaN, Inf or beyond a double)");
    return v;
}

int64_t TextErrors::whole(std::string_view word, size_t line, int64_t lo, int64_t hi, const std::string& what) const {
    double v = 0.0;
    int64_t out = 0;
    if (parseDecimal(word, v) != Number::Ok || !wholeValue(v, lo, hi, out))
        corrupt(line, what + " " + quotedWord(std::string(word)) + " is not a whole number from " + std::to_string(lo) +
                          " to " + std::to_string(hi));
    return out;
}

bool wholeValue(double v, int64_t lo, int64_t hi, int64_t& out) {
    if (!(v >= double(lo) && v <= double(hi)) || v != std::floor(v)) return false;
    out = int64_t(v);
    return true;
}

}  // namespace libbake::detail
