#include "access.hpp"

#include <httplib.h>
#undef _res

#include <algorithm>
#include <cctype>

#include "http_error.hpp"
#include "mograph/error.hpp"
#include "mograph/file_io.hpp"

namespace mograph::server {

bool constant_time_equal(std::string_view a, std::string_view b) {
    // Every byte of the longer one is visited and no branch depends on the contents.
    const size_t n = std::max(a.size(), b.size());
    unsigned diff = unsigned(a.size() ^ b.size());
    for (size_t i = 0; i < n; ++i) {
        unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
        unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
        diff |= unsigned(x ^ y);
    }
    return diff == 0;
}

std::string checked_write_token(std::string token, const std::string& what) {
    while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
    size_t start = 0;
    while (start < token.size() && std::isspace(static_cast<unsigned char>(token[start]))) ++start;
    token.erase(0, start);
    if (token.size() < 8) throw InputError(what + ": the write token must have at least 8 characters (e.g. from `head -c 18 /dev/urandom | base64`)");
    if (token.size() > 4096) throw InputError(what + ": the write token is longer than 4096 characters");
    for (unsigned char c : token)
        if (c <= 0x20 || c >= 0x7f) throw InputError(what + ": the write token must be one word of visible ASCII characters");
    return token;
}

std::string read_write_token(const std::string& file, const std::string& what) {
    std::string bytes;
    try {
        bytes = read_file(file);
    } catch (const std::exception&) {
        throw InputError(what + ": cannot read the token file " + file);
    }
    return checked_write_token(std::move(bytes), what + " (" + file + ")");
}

static std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

static std::string media_type(const std::string& content_type) {
    std::string t = content_type.substr(0, content_type.find(';'));
    while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
    while (!t.empty() && (t.front() == ' ' || t.front() == '\t')) t.erase(0, 1);
    return lower(t);
}

std::string normalize_origin(std::string_view origin) {
    std::string o = lower(origin);
    while (!o.empty() && o.back() == '/') o.pop_back();
    if (o.size() > 3 && o.compare(o.size() - 3, 3, ":80") == 0 && o.rfind("http://", 0) == 0) o.resize(o.size() - 3);
    return o;
}

// The host part of a Host header or an origin's authority: "[::1]:8080" -> "[::1]".
static std::string host_name(std::string authority) {
    if (!authority.empty() && authority[0] == '[') return authority.substr(0, authority.find(']') + 1);
    return authority.substr(0, authority.find(':'));
}

static bool loopback_name(const std::string& host) {
    std::string h = lower(host);
    return h == "localhost" || h == "[::1]" || h == "::1" || h.rfind("127.", 0) == 0;
}

AccessControl::AccessControl(AccessOptions options) : opt_(std::move(options)) {
    for (const auto& o : opt_.allow_origins) allowed_.push_back(normalize_origin(o));
    loopback_only_ = loopback_name(opt_.listen_host);
}

const char* AccessControl::writes() const {
    return opt_.read_only ? "read-only" : opt_.write_token.empty() ? "open" : "token";
}

bool AccessControl::own_origin(const httplib::Request& req, const std::string& origin) const {
    std::string host = req.get_header_value("Host");
    return !host.empty() && origin == normalize_origin("http://" + host);
}

std::string AccessControl::allowed_foreign_origin(const httplib::Request& req) const {
    if (!req.has_header("Origin")) return "";
    std::string origin = normalize_origin(req.get_header_value("Origin"));
    if (own_origin(req, origin)) return "";
    return std::find(allowed_.begin(), allowed_.end(), origin) != allowed_.end() ? req.get_header_value("Origin") : "";
}

void AccessControl::check_origin(const httplib::Request& req) const {
    std::string host = req.get_header_value("Host");
    if (req.has_header("Origin")) {
        std::string origin = normalize_origin(req.get_header_value("Origin"));
        bool listed = std::find(allowed_.begin(), allowed_.end(), origin) != allowed_.end();
        if (!own_origin(req, origin) && !listed)
            throw HttpError(403, "cross-origin write refused: a page from " + req.get_header_value("Origin") +
                                 " may not write to this server (start it with --allow-origin " + req.get_header_value("Origin") +
                                 " to allow that origin)");
        if (listed) return;
    }
    if (loopback_only_ && !host.empty() && !loopback_name(host_name(host)))
        throw HttpError(403, "write refused: the Host header '" + host + "' does not name this loopback server (" +
                             opt_.listen_host + "); a page may have pointed another name at it");
}

void AccessControl::check_token(const httplib::Request& req) const {
    static const std::vector<std::pair<std::string, std::string>> challenge = {{"WWW-Authenticate", "Bearer realm=\"mograph\""}};
    const std::string auth = req.get_header_value("Authorization");
    const std::string scheme = "bearer ";
    if (auth.size() <= scheme.size() || lower(auth.substr(0, scheme.size())) != scheme)
        throw HttpError(401, "this server needs its write token to " + std::string(req.method) +
                             ": send the header 'Authorization: Bearer <token>'", challenge);
    std::string given = auth.substr(scheme.size());
    while (!given.empty() && given.front() == ' ') given.erase(0, 1);
    while (!given.empty() && given.back() == ' ') given.pop_back();
    if (!constant_time_equal(given, opt_.write_token)) throw HttpError(403, "the write token is wrong");
}

void AccessControl::check_write(const httplib::Request& req, bool upload) const {
    check_origin(req);
    if (opt_.read_only)
        throw HttpError(403, "this server is read-only (--read-only): it serves the graphs and policies in its store; "
                             "uploads, builds and training are off");
    if (!opt_.write_token.empty()) check_token(req);
    const std::string want = upload ? "application/octet-stream" : "application/json";
    const std::string got = req.get_header_value("Content-Type");
    if (media_type(got) != want)
        throw HttpError(415, req.method + " " + req.path + " needs Content-Type: " + want + (upload ? ", the file's bytes" : "") +
                             (got.empty() ? " (none given)" : " (got '" + got + "')"));
}

}  // namespace mograph::server
