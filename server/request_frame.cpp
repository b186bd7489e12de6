#include "request_frame.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace mograph::server {

static bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
           });
}

static std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
    return s;
}

RequestFrame frame_request(std::string_view bytes, size_t max_head, size_t buffered_body) {
    RequestFrame f;
    size_t end = bytes.find("\r\n\r\n");
    if (end == std::string_view::npos || end + 4 > max_head) {
        f.state = bytes.size() > max_head ? RequestFrame::TooLarge : RequestFrame::Incomplete;
        return f;
    }
    f.state = RequestFrame::Complete;
    f.head_bytes = end + 4;
    bool chunked = false, expect_continue = false, has_length = false, bad_length = false;
    std::string_view head = bytes.substr(0, end + 2);
    size_t at = head.find("\r\n") + 2;  // past the request line
    while (at < head.size()) {
        size_t eol = head.find("\r\n", at);
        std::string_view line = head.substr(at, eol - at);
        at = eol + 2;
        size_t colon = line.find(':');
        if (colon == std::string_view::npos) continue;
        std::string_view name = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
        if (iequals(name, "Content-Length")) {
            has_length = true;
            bad_length = bad_length || value.empty() || value.size() > 18 ||
                         value.find_first_not_of("0123456789") != std::string_view::npos;
            if (!bad_length) f.content_length = std::stoull(std::string(value));
        } else if (iequals(name, "Transfer-Encoding")) {
            chunked = true;  // any coding: httplib reads (or refuses) it
        } else if (iequals(name, "Expect")) {
            expect_continue = iequals(value, "100-continue");
        }
    }
    if (bad_length || chunked) {
        f.content_length = 0;
        f.dispatch_bytes = f.head_bytes;
        return f;
    }
    f.length_known = true;
    f.bodyless = !has_length;  // no length and not chunked: no body (HTTP/1.1 for requests)
    f.dispatch_bytes = f.head_bytes + (expect_continue || !has_length ? 0 : std::min(f.content_length, buffered_body));
    return f;
}

}  // namespace mograph::server
