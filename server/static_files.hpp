// The web app as static files: safe path resolution (nothing outside the web root is ever
// served), MIME types, ETag revalidation and cache headers.
#pragma once
#include <optional>
#include <string>

namespace httplib { struct Request; struct Response; }

namespace mograph::server {

// The file under `root` that the URL path names, or nullopt when the path tries to leave the root
// (".." or "." segments, backslashes, NUL, control bytes) or names nothing. `url_path` is already
// percent-decoded (httplib decodes it), so "%2e%2e" arrives as ".." and "%2f" as "/" and both are
// rejected here like the plain forms. A folder maps to its index.html.
std::optional<std::string> resolve_static_path(const std::string& root, const std::string& url_path);

// Content type by extension. JavaScript carries a charset parameter on purpose: Debian's
// httplib brotli-compresses plain "application/javascript" and "text/*" on every request
// (about 2 s per MB here), and a type with a parameter is not on its list.
std::string mime_type(const std::string& path);

// Serves GET/HEAD of a static file; false when there is no such file (the caller answers 404).
bool serve_static(const std::string& root, const httplib::Request& req, httplib::Response& res);

}  // namespace mograph::server
