// Text scanning shared by the text loaders (BVH, ASF, AMC) and schedules: one set of blanks, one
// line reader, one way to quote a token in an error, and ONE number grammar. Private to core/src.
//
// The number grammar (every text format, every field):
//   number   = [sign] mantissa [exponent]
//   sign     = "+" | "-"
//   mantissa = digits ["." [digits]] | "." digits          ("1", "1.", "1.5", ".5")
//   exponent = ("e" | "E") [sign] digits                   ("1e5", "2.5E-3")
// The whole token must match: no blanks, no trailing characters ("1.2abc", "90,5", "1e" are not
// numbers), no hexadecimal ("0x1A"), any length. "inf", "infinity" and "nan" (any case, signed)
// are recognised only to be reported as NonFinite, and so is a number too large for a double
// ("1e999"): no loader lets a non-finite value through unless it says so (ASF limits may be
// "inf"). Values round to the nearest double (fast_float: correctly rounded, the same bits as
// glibc's and musl's strtod, so natively and in WASM); too small ones round to a subnormal or 0.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fast_float/fast_float.h>

#include "mograph/error.hpp"
#include "mograph/limits.hpp"

namespace mograph::scan {

// ---- characters ----------------------------------------------------------------------------

// Blanks inside a line (line ends are split off first).
inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }
inline char lower(char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; }
inline char upper(char c) { return c >= 'a' && c <= 'z' ? char(c - 'a' + 'A') : c; }

inline std::string lower(std::string_view t) {
    std::string s(t);
    for (char& c : s) c = lower(c);
    return s;
}
inline std::string upper(std::string_view t) {
    std::string s(t);
    for (char& c : s) c = upper(c);
    return s;
}

// ASCII case-insensitive equality.
inline bool iequal(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (lower(a[i]) != lower(b[i])) return false;
    return true;
}

// Without leading and trailing blanks (or the characters of `chars`).
inline std::string_view trim(std::string_view s, std::string_view chars = " \t\v\f") {
    const size_t b = s.find_first_not_of(chars);
    if (b == std::string_view::npos) return s.substr(s.size());
    return s.substr(b, s.find_last_not_of(chars) - b + 1);
}

// A token as an error message quotes it: at most 40 characters, non-printing bytes as '?'.
inline std::string shown(std::string_view t) {
    std::string s = "'";
    for (size_t i = 0; i < t.size() && i < 40; ++i) s += (t[i] >= 32 && t[i] < 127) ? t[i] : '?';
    if (t.size() > 40) s += "...";
    return s + "'";
}

// The blank-separated words of a line, appended to `out` (which the caller clears). False, with
// `out` holding the first max_words words, when the line has more.
inline bool split(std::string_view line, std::vector<std::string_view>& out, size_t max_words = size_t(-1)) {
    size_t i = 0, words = 0;
    const size_t n = line.size();
    while (i < n) {
        while (i < n && is_space(line[i])) ++i;
        const size_t b = i;
        while (i < n && !is_space(line[i])) ++i;
        if (i == b) continue;
        if (words++ == max_words) return false;
        out.push_back(line.substr(b, i - b));
    }
    return true;
}

// ---- numbers -------------------------------------------------------------------------------

enum class Number { Ok, NotANumber, NonFinite };

namespace detail {
inline bool non_finite_word(std::string_view t) {  // t without its sign
    return iequal(t, "inf") || iequal(t, "infinity") || iequal(t, "nan");
}
}  // namespace detail

// The grammar above. Ok: `out` is the value. NonFinite: `out` is +-inf or NaN. NotANumber:
// `out` is unchanged.
inline Number parse_number(std::string_view t, double& out) {
    const char* p = t.data();
    const char* const e = p + t.size();
    const bool plus = p != e && *p == '+';
    if (plus) ++p;  // fast_float reads '-' itself but, like from_chars, no '+'
    const char* const digits = (!plus && p != e && *p == '-') ? p + 1 : p;
    if (digits == e || !(is_digit(*digits) || *digits == '.')) {
        if (!detail::non_finite_word(std::string_view(digits, size_t(e - digits)))) return Number::NotANumber;
        const bool nan = lower(*digits) == 'n', neg = digits != p;  // digits != p: after a '-'
        out = nan ? std::numeric_limits<double>::quiet_NaN() : neg ? -HUGE_VAL : HUGE_VAL;
        return Number::NonFinite;
    }
    double v;
    const fast_float::from_chars_result r = fast_float::from_chars(p, e, v);
    if (r.ec != std::errc() || r.ptr != e) return Number::NotANumber;
    out = v;
    return std::isfinite(v) ? Number::Ok : Number::NonFinite;
}

// The error for token t that is not a number: "WHAT: expected a number, got 't'", or "a finite
// number" when t is inf, nan or too large for a double.
inline std::string number_error(std::string_view what, std::string_view t, Number r) {
    return std::string(what) + (r == Number::NonFinite ? ": expected a finite number, got " : ": expected a number, got ") +
           shown(t);
}

// A whole number: [sign] digits, at most `max_digits` digits (<= 18, so it fits in 64 bits).
inline bool parse_integer(std::string_view t, long long& out, size_t max_digits = 18) {
    size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
    const size_t n = t.size() - i;
    if (n == 0 || n > max_digits || n > 18) return false;
    long long v = 0;
    for (; i < t.size(); ++i) {
        if (!is_digit(t[i])) return false;
        v = v * 10 + (t[i] - '0');
    }
    out = t[0] == '-' ? -v : v;
    return true;
}

// ---- lines ---------------------------------------------------------------------------------

// Lines with 1-based numbers: "\n", "\r\n" and a lone "\r" each end one; a UTF-8 byte order mark
// at the start is skipped. A line longer than limits().max_line_bytes (without its end) is a
// ParseError naming the file, the line and the limit.
class Lines {
public:
    Lines(std::string_view text, const std::string& file) : text_(text), file_(file) {
        if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
    }
    bool next(std::string_view& line) {
        const size_t n = text_.size();
        if (pos_ >= n) return false;
        const char* s = text_.data();
        const size_t e = std::min(next_of('\n', next_lf_), next_of('\r', next_cr_));
        ++number_;
        if (e - pos_ > limits().max_line_bytes)
            throw ParseError(file_, number_, "line is longer than the limit of " +
                                                 std::to_string(limits().max_line_bytes) +
                                                 " bytes (limits().max_line_bytes)");
        line = text_.substr(pos_, e - pos_);
        pos_ = e < n ? e + ((s[e] == '\r' && e + 1 < n && s[e + 1] == '\n') ? 2 : 1) : e;
        return true;
    }
    long number() const { return number_ > 0 ? number_ : 1; }  // of the line last returned
    const std::string& file() const { return file_; }
    size_t bytes_left() const { return text_.size() - pos_; }
    // An upper bound on the lines left: the larger count of '\n' and '\r' (CRLF counts once).
    size_t lines_left() const {
        const std::string_view rest = text_.substr(pos_);
        const size_t lf = size_t(std::count(rest.begin(), rest.end(), '\n'));
        const size_t cr = size_t(std::count(rest.begin(), rest.end(), '\r'));
        return (lf > cr ? lf : cr) + 1;
    }

private:
    // The first c at or after pos_ (or the end), by memchr; `next` caches it, so each '\n' and
    // '\r' is searched for once whatever the line endings.
    size_t next_of(char c, size_t& next) {
        if (next == kUnknown || next < pos_) {
            const void* p = std::memchr(text_.data() + pos_, c, text_.size() - pos_);
            next = p ? size_t(static_cast<const char*>(p) - text_.data()) : text_.size();
        }
        return next;
    }
    static constexpr size_t kUnknown = size_t(-1);

    std::string_view text_;
    const std::string& file_;
    size_t pos_ = 0;
    long number_ = 0;
    size_t next_lf_ = kUnknown, next_cr_ = kUnknown;
};

// The non-blank lines of a text as words, '#' starting a comment to the end of the line (ASF,
// AMC). `tok` holds the words of the current line.
class TokenLines {
public:
    TokenLines(std::string_view text, const std::string& file) : lines_(text, file) {}
    bool next() {
        std::string_view l;
        while (lines_.next(l)) {
            if (size_t hash = l.find('#'); hash != std::string_view::npos) l = l.substr(0, hash);
            tok.clear();
            split(l, tok);
            if (!tok.empty()) return true;
        }
        return false;
    }
    long line() const { return lines_.number(); }
    size_t lines_left() const { return lines_.lines_left(); }
    size_t bytes_left() const { return lines_.bytes_left(); }
    [[noreturn]] void fail(const std::string& reason) const { throw ParseError(lines_.file(), line(), reason); }

    // Token t as a finite number (with allow_inf, +-inf too), else a ParseError naming `what`.
    double number(std::string_view t, std::string_view what, bool allow_inf = false) const {
        double v = 0;
        const Number r = parse_number(t, v);
        if (r != Number::Ok && !(allow_inf && r == Number::NonFinite && !std::isnan(v))) fail(number_error(what, t, r));
        return v;
    }
    // Token t as a whole number of at most max_digits digits, else a ParseError naming `what`.
    long long integer(std::string_view t, std::string_view what, size_t max_digits = 9) const {
        long long v = 0;
        if (!parse_integer(t, v, max_digits)) fail(std::string(what) + ": expected a whole number, got " + shown(t));
        return v;
    }

    std::vector<std::string_view> tok;

private:
    Lines lines_;
};

}  // namespace mograph::scan
