// Where one HTTP/1.1 request ends in the bytes received so far: the connection loop waits until
// a request's head (and a small body) is all there before a thread takes it. Only the framing
// headers are read here (Content-Length, Transfer-Encoding, Expect); httplib parses the rest.
#pragma once
#include <cstddef>
#include <string_view>

namespace mograph::server {

struct RequestFrame {
    enum State { Incomplete, Complete, TooLarge } state = Incomplete;
    size_t head_bytes = 0;       // request line + headers + the blank line
    size_t content_length = 0;   // 0 when absent
    bool length_known = false;   // a valid Content-Length, or no body at all (no length, not chunked)
    bool bodyless = false;       // no Content-Length, not chunked: the request ends with its head
    size_t dispatch_bytes = 0;   // bytes to hold before a thread takes the request
};

// max_head: a head longer than this is TooLarge. buffered_body: at most this much body is
// waited for; chunked bodies, Expect: 100-continue and odd lengths are left to httplib.
RequestFrame frame_request(std::string_view bytes, size_t max_head, size_t buffered_body);

}  // namespace mograph::server
