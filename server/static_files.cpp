#include "static_files.hpp"

#include <httplib.h>
#undef _res  // httplib.h pulls in <resolv.h>, whose _res macro breaks Eigen's headers

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

namespace mograph::server {

std::optional<std::string> resolve_static_path(const std::string& root, const std::string& url_path) {
    if (root.empty() || url_path.empty() || url_path[0] != '/') return std::nullopt;
    std::string rel;
    size_t i = 1;
    while (i <= url_path.size()) {
        size_t j = url_path.find('/', i);
        if (j == std::string::npos) j = url_path.size();
        std::string seg = url_path.substr(i, j - i);
        i = j + 1;
        if (seg.empty()) continue;                   // "//" collapses
        if (seg == "." || seg == "..") return std::nullopt;
        for (unsigned char c : seg)
            if (c < 0x20 || c == 0x7f || c == '\\' || c == ':') return std::nullopt;
        if (seg[0] == '.') return std::nullopt;      // no dot files (.git, .env)
        rel += "/" + seg;
    }
    std::string full = root + rel;
    struct stat st {};
    if (::stat(full.c_str(), &st) != 0) return std::nullopt;
    if (S_ISDIR(st.st_mode)) {
        full += "/index.html";
        if (::stat(full.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
    } else if (!S_ISREG(st.st_mode)) {
        return std::nullopt;
    }
    return full;
}

std::string mime_type(const std::string& path) {
    auto dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
    if (ext == "js" || ext == "mjs") return "application/javascript; charset=utf-8";
    if (ext == "wasm") return "application/wasm";
    if (ext == "css") return "text/css; charset=utf-8";
    if (ext == "json" || ext == "map") return "application/json; charset=utf-8";
    if (ext == "png") return "image/png";
    if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
    if (ext == "svg") return "image/svg+xml; charset=utf-8";
    if (ext == "ico") return "image/x-icon";
    if (ext == "txt" || ext == "md" || ext == "bvh" || ext == "asf" || ext == "amc" || ext == "csv")
        return "text/plain; charset=utf-8";
    return "application/octet-stream";
}

bool serve_static(const std::string& root, const httplib::Request& req, httplib::Response& res) {
    auto file = resolve_static_path(root, req.path);
    if (!file) return false;
    struct stat st {};
    if (::stat(file->c_str(), &st) != 0) return false;
    // Weak validator from size and modification time: cheap, and changes on every rebuild.
    std::ostringstream tag;
    tag << "W/\"" << std::hex << st.st_size << "-" << st.st_mtim.tv_sec << "-" << st.st_mtim.tv_nsec << "\"";
    const std::string etag = tag.str();
    bool html = mime_type(*file).rfind("text/html", 0) == 0;
    bool vendor = req.path.rfind("/vendor/", 0) == 0;  // pinned library versions
    res.set_header("ETag", etag);
    // index.html always revalidates (it names everything else); vendored libraries change only
    // with package-lock.json; our own modules revalidate by ETag (a 304 costs no body).
    res.set_header("Cache-Control", html ? "no-cache" : vendor ? "public, max-age=3600" : "no-cache");
    if (req.get_header_value("If-None-Match") == etag) {
        res.status = 304;
        return true;
    }
    std::ifstream in(*file, std::ios::binary);
    if (!in) return false;
    std::ostringstream body;
    body << in.rdbuf();
    res.status = 200;
    res.set_content(body.str(), mime_type(*file).c_str());
    return true;
}

}  // namespace mograph::server
