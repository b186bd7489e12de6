// Who may write to the server. Reads (GET) stay open to everyone; every POST passes, in order:
//   1. its Origin: absent (not a browser), the server's own, or one of --allow-origin; and on a
//      server bound to loopback its Host must name loopback too (a page that re-pointed its own
//      name at 127.0.0.1, "DNS rebinding", is refused)                              -> 403
//   2. --read-only: no writes at all                                                 -> 403
//   3. --write-token: "Authorization: Bearer <token>", compared in constant time     -> 401 / 403
//   4. its Content-Type: application/json, or application/octet-stream for uploads. A page on
//      another site can only send text/plain, form or multipart bodies without the browser
//      asking first (CORS preflight), so these never reach a handler                 -> 415
// Refusals are HttpError (http_error.hpp). The token is never logged nor echoed.
#pragma once
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace httplib { struct Request; }

namespace mograph::server {

struct AccessOptions {
    std::string write_token;                 // "" = anyone may write
    bool read_only = false;
    std::vector<std::string> allow_origins;  // foreign origins that may write, e.g. "http://lab:9000"
    std::string listen_host = "127.0.0.1";   // loopback: Host names must be loopback for writes
};

// Equal bytes, in a time that depends on the lengths only (not on where they differ).
bool constant_time_equal(std::string_view a, std::string_view b);

// The token in `file` (surrounding whitespace removed). Throws InputError naming the file when
// it is missing, empty, shorter than 8 characters or holds spaces or control bytes; the
// message never includes the token. `what` names the source in messages ("--write-token FILE").
std::string read_write_token(const std::string& file, const std::string& what);
// The same checks for a token given directly (MOGRAPH_WRITE_TOKEN).
std::string checked_write_token(std::string token, const std::string& what);

// "http://Host:port" lower-cased, without a trailing slash or the default port 80.
std::string normalize_origin(std::string_view origin);

class AccessControl {
public:
    explicit AccessControl(AccessOptions options);

    // Throws HttpError when `req` may not write. upload: the body is a file, not JSON.
    void check_write(const httplib::Request& req, bool upload) const;
    // The request's Origin when it is a foreign origin listed in --allow-origin ("" otherwise):
    // such pages get CORS headers so that they can read the replies.
    std::string allowed_foreign_origin(const httplib::Request& req) const;
    // What /api/health says about writes: "open", "token" or "read-only".
    const char* writes() const;
    bool default_config() const { return writes()[0] == 'o' && opt_.allow_origins.empty(); }

private:
    bool own_origin(const httplib::Request& req, const std::string& origin) const;
    void check_origin(const httplib::Request& req) const;
    void check_token(const httplib::Request& req) const;

    AccessOptions opt_;
    std::vector<std::string> allowed_;  // normalized
    bool loopback_only_;
};

}  // namespace mograph::server
