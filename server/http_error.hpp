// A refusal with its own status code (401, 403, 415, 429, 507 ...) and headers, thrown by the
// access checks, the limits and the quota; routes answer it as JSON {"error": message}. A job
// that fails with one keeps its status for the artifact's URL (a build that found the store
// full answers 507 there).
#pragma once
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mograph::server {

struct HttpError : std::runtime_error {
    int status;
    std::vector<std::pair<std::string, std::string>> headers;  // e.g. Retry-After, WWW-Authenticate
    HttpError(int status_, const std::string& message, std::vector<std::pair<std::string, std::string>> headers_ = {})
        : std::runtime_error(message), status(status_), headers(std::move(headers_)) {}
};

}  // namespace mograph::server
