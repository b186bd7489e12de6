// Sharded transition search (TransitionOptions::exchange, the engine of `mpirun -np N graph
// build`): N in-process "ranks" on threads exchange through a barrier. Their union must be the
// one-process search: the same minima count, the same selection, bit for bit, for uneven shard
// counts, for shards left without a tile, and with each shard's own second grid pass.
#include <gtest/gtest.h>

#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

#include "mograph/error.hpp"
#include "mograph/grid_image.hpp"
#include "mograph/point_clouds.hpp"
#include "mograph/synthetic.hpp"
#include "mograph/transitions.hpp"

using namespace mograph;

namespace {

// What MPI_Allreduce(SUM) and MPI_Gatherv to rank 0 do, for threads.
class ThreadJob {
public:
    explicit ThreadJob(int ranks) : ranks_(ranks), parts_(size_t(ranks)) {}

    ShardExchange exchange(int rank) {
        ShardExchange x;
        x.shard = {rank, ranks_};
        x.sum = [this](int64_t v) { return sum(v); };
        x.gather = [this, rank](const std::vector<char>& b) { return gather(rank, b); };
        return x;
    }

private:
    int64_t sum(int64_t v) {
        std::unique_lock<std::mutex> lock(mu_);
        acc_ += v;
        arrive(lock);
        return total_;
    }
    std::vector<char> gather(int rank, const std::vector<char>& bytes) {
        std::unique_lock<std::mutex> lock(mu_);
        parts_[size_t(rank)] = bytes;
        arrive(lock);
        std::vector<char> all;
        if (rank == 0)
            for (const auto& p : parts_) all.insert(all.end(), p.begin(), p.end());
        arrive(lock);  // no rank sends its next bytes before rank 0 has these
        return all;
    }
    // A barrier: the last to arrive publishes the sum and wakes the others.
    void arrive(std::unique_lock<std::mutex>& lock) {
        const int gen = generation_;
        if (++arrived_ == ranks_) {
            total_ = acc_;
            acc_ = 0;
            arrived_ = 0;
            ++generation_;
            cv_.notify_all();
        } else {
            cv_.wait(lock, [&] { return generation_ != gen; });
        }
    }

    const int ranks_;
    std::mutex mu_;
    std::condition_variable cv_;
    int arrived_ = 0, generation_ = 0;
    int64_t acc_ = 0, total_ = 0;
    std::vector<std::vector<char>> parts_;
};

std::vector<TransitionSearch> run_sharded(const std::vector<PointClouds>& clips, TransitionOptions opt, int ranks) {
    ThreadJob job(ranks);
    std::vector<ShardExchange> xs;
    for (int r = 0; r < ranks; ++r) xs.push_back(job.exchange(r));
    std::vector<TransitionSearch> out(static_cast<size_t>(ranks));
    std::vector<std::thread> threads;
    for (int r = 0; r < ranks; ++r)
        threads.emplace_back([&, r] {
            TransitionOptions o = opt;
            o.exchange = &xs[size_t(r)];
            out[size_t(r)] = find_transitions(clips, o);
        });
    for (auto& t : threads) t.join();
    return out;
}

void expect_same_selection(const TransitionSearch& a, const TransitionSearch& b, const std::string& what) {
    ASSERT_EQ(a.selected.size(), b.selected.size()) << what;
    for (size_t n = 0; n < a.selected.size(); ++n) {
        const Transition &x = a.selected[n], &y = b.selected[n];
        EXPECT_EQ(x.clip_a, y.clip_a) << what;
        EXPECT_EQ(x.frame_a, y.frame_a) << what;
        EXPECT_EQ(x.clip_b, y.clip_b) << what;
        EXPECT_EQ(x.frame_b, y.frame_b) << what;
        EXPECT_EQ(std::memcmp(&x.distance, &y.distance, sizeof x.distance), 0) << what;
        EXPECT_EQ(std::memcmp(&x.align.theta, &y.align.theta, sizeof x.align.theta), 0) << what;
    }
}

std::vector<PointClouds> corpus_points(int clips, double seconds) {
    std::vector<PointClouds> out;
    for (const Motion& m : make_walker_corpus(clips, seconds)) out.push_back(motion_points(m));
    return out;
}

}  // namespace

TEST(ShardedTransitions, UnionOfShardsIsTheOneProcessSearch) {
    const std::vector<PointClouds> clips = corpus_points(3, 14);
    TransitionOptions opt;
    opt.tile = 48;  // many small tiles, so shards split clip pairs in the middle
    opt.threads = 1;
    const TransitionSearch one = find_transitions(clips, opt);
    ASSERT_GT(one.selected.size(), 50u);
    for (int ranks : {1, 2, 3, 7}) {
        const std::vector<TransitionSearch> parts = run_sharded(clips, opt, ranks);
        const std::string what = std::to_string(ranks) + " ranks";
        int64_t pairs = 0, sent = 0;
        for (int r = 0; r < ranks; ++r) {
            EXPECT_EQ(parts[size_t(r)].minima, one.minima) << what;  // every rank knows the total
            EXPECT_EQ(parts[size_t(r)].pairs, one.pairs) << what;
            if (r > 0) EXPECT_TRUE(parts[size_t(r)].selected.empty()) << what;
            pairs += parts[size_t(r)].grid.pairs;
            sent += parts[size_t(r)].sent_bytes;
        }
        EXPECT_EQ(pairs, one.pairs) << what << ": the shards cover the grid exactly once";
        EXPECT_LE(sent, int64_t(ranks) * int64_t(one.selected.size()) * 12) << what;
        expect_same_selection(parts[0], one, what);
    }
}

TEST(ShardedTransitions, MoreRanksThanTilesAndSecondPasses) {
    const std::vector<PointClouds> clips = corpus_points(2, 8);
    TransitionOptions opt;
    opt.tile = 1024;  // one tile per clip pair: 3 tasks, so 5 ranks leave some without work
    opt.threads = 1;
    const TransitionSearch one = find_transitions(clips, opt);
    const std::vector<TransitionSearch> idle = run_sharded(clips, opt, 5);
    expect_same_selection(idle[0], one, "5 ranks, 3 tiles");
    opt.tile = 40;
    opt.max_candidates = 2;  // every shard's store falls short: each runs its own second pass
    const std::vector<TransitionSearch> again = run_sharded(clips, opt, 3);
    for (const auto& p : again) EXPECT_EQ(p.grid_passes, 2);
    expect_same_selection(again[0], one, "second passes");
}

TEST(ShardedTransitions, BadShardsAndOptionsAreInputErrors) {
    const std::vector<PointClouds> clips = corpus_points(1, 6);
    ShardExchange x;
    x.shard = {2, 2};
    x.sum = [](int64_t v) { return v; };
    x.gather = [](const std::vector<char>& b) { return b; };
    TransitionOptions opt;
    opt.exchange = &x;
    EXPECT_THROW(find_transitions(clips, opt), InputError);  // shard 2 of 2 does not exist
    x.shard = {0, 1};
    opt.keep_minima = true;
    EXPECT_THROW(find_transitions(clips, opt), InputError);
    opt.keep_minima = false;
    x.gather = nullptr;
    EXPECT_THROW(find_transitions(clips, opt), InputError);
    EXPECT_THROW(make_walker_corpus(0, 5), InputError);
}

// The picture of a sharded build: each rank paints its tiles, rank 0 pools them into the one
// process's picture (same distances, marks, colours and minima count).
TEST(ShardedTransitions, PooledGridPictureIsTheOneProcessPicture) {
    const std::vector<PointClouds> clips = corpus_points(3, 10);
    TransitionOptions opt;
    opt.tile = 40;
    opt.threads = 1;
    GridPainter whole(96);  // blocks of several entries, so pixels straddle shards
    const TransitionSearch one = grid_pass(clips, opt, {}, &whole);
    ASSERT_GT(whole.image().block, 1);
    ASSERT_GT(one.selected.size(), 20u);
    for (int ranks : {2, 3}) {
        ThreadJob job(ranks);
        std::vector<ShardExchange> xs;
        for (int r = 0; r < ranks; ++r) xs.push_back(job.exchange(r));
        std::vector<GridPainter> painters(size_t(ranks), GridPainter(96));
        std::vector<std::thread> threads;
        for (int r = 0; r < ranks; ++r)
            threads.emplace_back([&, r] {
                TransitionOptions o = opt;
                o.exchange = &xs[size_t(r)];
                grid_pass(clips, o, {}, &painters[size_t(r)]);
            });
        for (auto& t : threads) t.join();
        const GridImage &a = painters[0].image(), &b = whole.image();
        const std::string what = std::to_string(ranks) + " ranks";
        EXPECT_EQ(a.local_minima, b.local_minima) << what;
        EXPECT_EQ(a.selected, b.selected) << what;
        ASSERT_EQ(a.distance.size(), b.distance.size()) << what;
        EXPECT_EQ(std::memcmp(a.distance.data(), b.distance.data(), a.distance.size() * sizeof(float)), 0) << what;
        EXPECT_TRUE(a.mark == b.mark) << what;
        EXPECT_TRUE(a.rgb == b.rgb) << what;
        // a lone rank's part is not the whole picture (the test can fail)
        EXPECT_NE(painters[1].image().local_minima, b.local_minima) << what;
    }
}
