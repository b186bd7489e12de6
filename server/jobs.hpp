// Long work (graph builds, training) on a bounded pool of worker threads. Jobs are keyed by the
// content id of what they produce, so concurrent identical requests share one job
// (single-flight): submit() with an id already queued, running or done returns that job.
#pragma once
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace mograph::server {

enum class JobState { Queued, Running, Done, Failed };
const char* job_state_name(JobState s);

class Job {
public:
    Job(std::string id, std::string kind, std::string result_url)
        : id_(std::move(id)), kind_(std::move(kind)), result_url_(std::move(result_url)) {}
    const std::string& id() const { return id_; }
    const std::string& kind() const { return kind_; }
    JobState state() const;
    // Called by the work function (any thread): stage name and fraction in [0, 1].
    void progress(const std::string& stage, double fraction);
    nlohmann::json status_json() const;  // {id, kind, state, stage, progress, error?, result?}
    // The HTTP status a failed job's artifact answers with: 422 (bad data), or the status of
    // the HttpError it failed with (507: the store was full).
    int error_status() const;
    // True once the pool shuts down: work that can stop early (a build handed to another
    // process, which is then stopped) does; in-process work runs to its end.
    bool cancelled() const { return cancelled_; }

private:
    friend class JobPool;
    std::string id_, kind_, result_url_;
    mutable std::mutex mutex_;
    JobState state_ = JobState::Queued;
    std::string stage_ = "queued";
    double fraction_ = 0;
    std::string error_;
    int error_status_ = 422;
    std::atomic<bool> cancelled_{false};
    std::function<void(Job&)> work_;
};

class JobPool {
public:
    JobPool(int workers, size_t max_queued);
    ~JobPool();  // cancels and finishes running jobs, drops queued ones
    JobPool(const JobPool&) = delete;
    JobPool& operator=(const JobPool&) = delete;

    struct Submitted {
        std::shared_ptr<Job> job;  // null when the queue is full
        bool created = false;      // false: an existing job with this id was returned
    };
    // work throws to fail the job (its what() becomes the error). A failed job is replaced by a
    // new attempt; a queued, running or done one is returned as is.
    Submitted submit(const std::string& id, const std::string& kind, const std::string& result_url,
                     std::function<void(Job&)> work);
    std::shared_ptr<Job> find(const std::string& id) const;
    // Forgets a finished job (its artifact was removed from the store): the next request for
    // it starts a new one instead of pointing at the gone artifact.
    void forget(const std::string& id);

    // Counters for /api/health and the tests: every job that started running, and how each ended.
    uint64_t started() const { return started_; }
    uint64_t succeeded() const { return succeeded_; }
    uint64_t failed() const { return failed_; }
    size_t queued() const;
    int workers() const { return int(threads_.size()); }

private:
    void run();
    void forget_old_locked();

    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<std::shared_ptr<Job>> queue_;
    std::map<std::string, std::shared_ptr<Job>> jobs_;  // id -> latest attempt
    std::deque<std::string> finished_order_;            // to bound jobs_
    size_t max_queued_;
    bool stopping_ = false;
    std::vector<std::thread> threads_;
    std::atomic<uint64_t> started_{0}, succeeded_{0}, failed_{0};
};

}  // namespace mograph::server
