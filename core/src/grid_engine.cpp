#include "grid_engine.hpp"

#include <algorithm>
#include <exception>

#if !defined(__EMSCRIPTEN__) || defined(__EMSCRIPTEN_PTHREADS__)
#include <condition_variable>
#include <mutex>
#include <thread>
#define MOGRAPH_GRID_THREADS 1
#endif

namespace mograph::detail {

int grid_workers(int threads) {
#ifdef MOGRAPH_GRID_THREADS
    int n = threads > 0 ? threads : int(std::thread::hardware_concurrency());
    return std::clamp(n, 1, 8);
#else
    (void)threads;
    return 1;
#endif
}

void run_workers(int workers, const std::function<void(int worker)>& f) {
#ifdef MOGRAPH_GRID_THREADS
    if (workers > 1) {
        std::mutex mu;
        std::exception_ptr failure;
        auto guarded = [&](int w) {
            try {
                f(w);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mu);
                if (!failure) failure = std::current_exception();
            }
        };
        std::vector<std::thread> pool;
        for (int w = 1; w < workers; ++w) pool.emplace_back(guarded, w);
        guarded(0);
        for (auto& th : pool) th.join();
        if (failure) std::rethrow_exception(failure);
        return;
    }
#endif
    (void)workers;
    f(0);
}

namespace {

// Progress in steps of 1/200 of the tasks (and always the last one).
struct ProgressSteps {
    const Progress& progress;
    size_t T, step, last = 0;
    ProgressSteps(const Progress& p, size_t t) : progress(p), T(t), step(std::max<size_t>(1, t / 200)) {}
    void report(size_t done) {
        if (!progress || done == last || (done < T && done - last < step)) return;
        last = done;
        progress("grid", double(done) / double(T));
    }
};

#ifdef MOGRAPH_GRID_THREADS
struct Loop {
    Loop(size_t t, size_t s, bool o) : T(t), slots(s), ordered(o), done(t, 0) {}
    size_t T, slots;
    bool ordered;
    std::mutex mu;
    std::condition_variable cv;
    size_t next = 0, visited = 0, completed = 0;
    std::vector<char> done;
    bool stop = false;
    std::exception_ptr failure;

    bool can_claim() const { return next < T && (!ordered || next < visited + slots); }
    bool finished() const { return ordered ? visited == T : completed == T; }
    void fail() {
        {
            std::lock_guard<std::mutex> lock(mu);
            if (!failure) failure = std::current_exception();
            stop = true;
        }
        cv.notify_all();
    }
    void mark_done(size_t q) {
        {
            std::lock_guard<std::mutex> lock(mu);
            done[q] = 1;
            ++completed;
        }
        cv.notify_all();
    }
};

void worker_loop(Loop& L, int w, const std::function<void(size_t, int)>& compute) {
    for (;;) {
        size_t q;
        {
            std::unique_lock<std::mutex> lock(L.mu);
            L.cv.wait(lock, [&] { return L.stop || L.next >= L.T || L.can_claim(); });
            if (L.stop || L.next >= L.T) return;
            q = L.next++;
        }
        try {
            compute(q, w);
        } catch (...) {
            L.fail();
            return;
        }
        L.mark_done(q);
    }
}

// The calling thread: visits finished tiles in order when it can, computes tasks otherwise.
void caller_loop(Loop& L, const std::function<void(size_t, int)>& compute, const std::function<void(size_t)>& visit,
                 ProgressSteps& steps) {
    for (;;) {
        bool visiting = false;
        size_t q = 0, progress_count = 0;
        {
            std::unique_lock<std::mutex> lock(L.mu);
            for (;;) {
                if (L.stop || L.finished()) return;
                if (L.ordered && L.visited < L.T && L.done[L.visited]) {
                    visiting = true;
                    q = L.visited;
                    break;
                }
                if (L.can_claim()) {
                    q = L.next++;
                    break;
                }
                L.cv.wait(lock);
            }
        }
        try {
            if (visiting) visit(q);
            else compute(q, 0);
        } catch (...) {
            L.fail();
            return;
        }
        if (visiting) {
            {
                std::lock_guard<std::mutex> lock(L.mu);
                L.visited = q + 1;
                progress_count = L.visited;
            }
            L.cv.notify_all();
        } else {
            L.mark_done(q);
            std::lock_guard<std::mutex> lock(L.mu);
            progress_count = L.ordered ? L.visited : L.completed;
        }
        try {
            steps.report(progress_count);
        } catch (...) {
            L.fail();
            return;
        }
    }
}
#endif

}  // namespace

void run_tasks(size_t T, int workers, size_t slots, const std::function<void(size_t, int)>& compute,
               const std::function<void(size_t)>& visit, const Progress& progress) {
    ProgressSteps steps(progress, T);
#ifdef MOGRAPH_GRID_THREADS
    if (workers > 1 && T > 1) {
        Loop L(T, std::max<size_t>(1, slots), bool(visit));
        std::vector<std::thread> pool;
        for (int w = 1; w < workers; ++w) pool.emplace_back([&L, w, &compute] { worker_loop(L, w, compute); });
        caller_loop(L, compute, visit, steps);
        {
            std::lock_guard<std::mutex> lock(L.mu);
            L.stop = true;
        }
        L.cv.notify_all();
        for (auto& th : pool) th.join();
        if (L.failure) std::rethrow_exception(L.failure);
        steps.report(T);
        return;
    }
#endif
    (void)workers;
    (void)slots;
    for (size_t q = 0; q < T; ++q) {
        compute(q, 0);
        if (visit) visit(q);
        steps.report(q + 1);
    }
}

}  // namespace mograph::detail
