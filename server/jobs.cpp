#include "jobs.hpp"

#include <algorithm>

#include "http_error.hpp"

namespace mograph::server {

constexpr size_t kKeepFinishedJobs = 1000;  // status of older finished jobs is forgotten

const char* job_state_name(JobState s) {
    switch (s) {
        case JobState::Queued: return "queued";
        case JobState::Running: return "running";
        case JobState::Done: return "done";
        case JobState::Failed: return "failed";
    }
    return "?";
}

JobState Job::state() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
}

void Job::progress(const std::string& stage, double fraction) {
    std::lock_guard<std::mutex> lock(mutex_);
    stage_ = stage;
    fraction_ = std::clamp(fraction, 0.0, 1.0);
}

int Job::error_status() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_status_;
}

nlohmann::json Job::status_json() const {
    std::lock_guard<std::mutex> lock(mutex_);
    nlohmann::json j = {{"id", id_}, {"kind", kind_}, {"state", job_state_name(state_)},
                        {"stage", stage_}, {"progress", fraction_}};
    if (state_ == JobState::Failed) j["error"] = error_;
    if (state_ == JobState::Done) j["result"] = result_url_;
    return j;
}

JobPool::JobPool(int workers, size_t max_queued) : max_queued_(max_queued) {
    workers = std::max(1, workers);
    for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { run(); });
}

JobPool::~JobPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
        queue_.clear();
        for (auto& [id, job] : jobs_) job->cancelled_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
}

JobPool::Submitted JobPool::submit(const std::string& id, const std::string& kind,
                                   const std::string& result_url, std::function<void(Job&)> work) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = jobs_.find(id); it != jobs_.end() && it->second->state() != JobState::Failed)
        return {it->second, false};
    if (queue_.size() >= max_queued_) return {nullptr, false};
    auto job = std::make_shared<Job>(id, kind, result_url);
    job->work_ = std::move(work);
    jobs_[id] = job;
    queue_.push_back(job);
    cv_.notify_one();
    return {job, true};
}

std::shared_ptr<Job> JobPool::find(const std::string& id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = jobs_.find(id);
    return it == jobs_.end() ? nullptr : it->second;
}

void JobPool::forget(const std::string& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = jobs_.find(id);
    if (it != jobs_.end() && (it->second->state() == JobState::Done || it->second->state() == JobState::Failed))
        jobs_.erase(it);
}

size_t JobPool::queued() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
}

void JobPool::forget_old_locked() {
    while (finished_order_.size() > kKeepFinishedJobs) {
        auto it = jobs_.find(finished_order_.front());
        if (it != jobs_.end() && (it->second->state() == JobState::Done || it->second->state() == JobState::Failed))
            jobs_.erase(it);
        finished_order_.pop_front();
    }
}

void JobPool::run() {
    for (;;) {
        std::shared_ptr<Job> job;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
            if (stopping_) return;
            job = queue_.front();
            queue_.pop_front();
        }
        {
            std::lock_guard<std::mutex> lock(job->mutex_);
            job->state_ = JobState::Running;
            job->stage_ = "running";
        }
        ++started_;
        std::string error;
        bool ok = true;
        int status = 422;
        try {
            job->work_(*job);
        } catch (const HttpError& e) {
            ok = false;
            error = e.what();
            status = e.status;
        } catch (const std::exception& e) {
            ok = false;
            error = e.what();
        } catch (...) {
            ok = false;
            error = "unknown error";
        }
        // Free what the closure captured (loaded motions, its pins on the store, the client's
        // job slot) before the job shows as finished, and outside its lock: releasing a pin
        // takes the quota's lock, which an eviction holds while it forgets finished jobs.
        job->work_ = nullptr;
        {
            std::lock_guard<std::mutex> lock(job->mutex_);
            job->state_ = ok ? JobState::Done : JobState::Failed;
            job->error_ = error;
            job->error_status_ = status;
            if (ok) { job->stage_ = "done"; job->fraction_ = 1.0; }
        }
        ++(ok ? succeeded_ : failed_);
        std::lock_guard<std::mutex> lock(mutex_);
        finished_order_.push_back(job->id());
        forget_old_locked();
    }
}

}  // namespace mograph::server
