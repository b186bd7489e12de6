// Per-client limits, a client being its remote address: requests per second (a token bucket:
// `rate` tokens a second, at most `burst` saved up) and jobs in flight (builds and training runs
// it started that are queued or running). Over either: 429 with Retry-After (HttpError).
// Both are off by default (0). Behind a proxy every client has the proxy's address.
#pragma once
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace mograph::server {

struct ClientLimitOptions {
    double rate = 0;    // requests per second and client; 0 = no limit
    double burst = 0;   // bucket size; 0 = max(1, 2 x rate)
    int jobs = 0;       // jobs in flight per client; 0 = no limit
};

class ClientLimits {
public:
    explicit ClientLimits(ClientLimitOptions options);

    // One request from `client`: throws HttpError 429 when its bucket is empty.
    void admit_request(const std::string& client);

    // A slot for one more job of `client` (throws HttpError 429 when it has `jobs` in flight).
    // The job holds the slot until it ends; dropping it frees it.
    using JobSlot = std::shared_ptr<void>;
    JobSlot take_job_slot(const std::string& client);
    int jobs_in_flight(const std::string& client) const;

    uint64_t refused_requests() const { return refused_requests_; }
    uint64_t refused_jobs() const { return refused_jobs_; }
    bool active() const { return opt_.rate > 0 || opt_.jobs > 0; }
    const ClientLimitOptions& options() const { return opt_; }

private:
    struct Client {
        double tokens = 0;
        std::chrono::steady_clock::time_point refilled;
        int jobs = 0;
    };
    Client& client_locked(const std::string& address, std::chrono::steady_clock::time_point now);

    ClientLimitOptions opt_;
    mutable std::mutex mutex_;
    std::map<std::string, Client> clients_;
    uint64_t refused_requests_ = 0, refused_jobs_ = 0;
};

}  // namespace mograph::server
