#include "client_limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "http_error.hpp"

namespace mograph::server {

constexpr size_t kMaxClients = 10000;  // remembered addresses; idle full buckets are forgotten

static std::string number(double v) {
    char t[32];
    std::snprintf(t, sizeof t, "%g", v);
    return t;
}

ClientLimits::ClientLimits(ClientLimitOptions options) : opt_(options) {
    if (opt_.rate > 0 && opt_.burst <= 0) opt_.burst = std::max(1.0, 2 * opt_.rate);
}

ClientLimits::Client& ClientLimits::client_locked(const std::string& address, std::chrono::steady_clock::time_point now) {
    auto it = clients_.find(address);
    if (it != clients_.end()) return it->second;
    if (clients_.size() >= kMaxClients) {
        // Forget clients whose bucket has refilled and who run no job: they start full again.
        for (auto c = clients_.begin(); c != clients_.end();) {
            double t = c->second.tokens + std::chrono::duration<double>(now - c->second.refilled).count() * opt_.rate;
            if (c->second.jobs == 0 && t >= opt_.burst) c = clients_.erase(c);
            else ++c;
        }
    }
    Client& c = clients_[address];
    c.tokens = opt_.burst;
    c.refilled = now;
    return c;
}

void ClientLimits::admit_request(const std::string& client) {
    if (opt_.rate <= 0) return;
    auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    Client& c = client_locked(client, now);
    c.tokens = std::min(opt_.burst, c.tokens + std::chrono::duration<double>(now - c.refilled).count() * opt_.rate);
    c.refilled = now;
    if (c.tokens >= 1) {
        c.tokens -= 1;
        return;
    }
    ++refused_requests_;
    int wait = std::max(1, int(std::ceil((1 - c.tokens) / opt_.rate)));
    throw HttpError(429, "too many requests from " + client + ": at most " + number(opt_.rate) +
                         " a second (bursts of " + number(opt_.burst) + "); retry in " + std::to_string(wait) + " s",
                    {{"Retry-After", std::to_string(wait)}});
}

ClientLimits::JobSlot ClientLimits::take_job_slot(const std::string& client) {
    if (opt_.jobs <= 0) return nullptr;
    std::lock_guard<std::mutex> lock(mutex_);
    Client& c = client_locked(client, std::chrono::steady_clock::now());
    if (c.jobs >= opt_.jobs) {
        ++refused_jobs_;
        throw HttpError(429, "too many jobs in flight from " + client + ": at most " + std::to_string(opt_.jobs) +
                             " builds or training runs at once; retry when one has finished (GET /api/jobs/{id})",
                        {{"Retry-After", "2"}});
    }
    ++c.jobs;
    // The slot gives the job back when the last copy of it goes (the job's closure, after it ran).
    return JobSlot(nullptr, [this, client](void*) {
        std::lock_guard<std::mutex> l(mutex_);
        auto it = clients_.find(client);
        if (it != clients_.end() && it->second.jobs > 0) --it->second.jobs;
    });
}

int ClientLimits::jobs_in_flight(const std::string& client) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = clients_.find(client);
    return it == clients_.end() ? 0 : it->second.jobs;
}

}  // namespace mograph::server
