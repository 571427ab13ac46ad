// The output writer's queue: jobs in order on one thread, a bounded number
// waiting, a failure that reaches the caller and drops the jobs after it.
#include "run/write_queue.hpp"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

using fountain::WriteQueue;

TEST(WriteQueue, RunsTheJobsInOrderOnAnotherThread) {
    std::vector<int> order;
    std::thread::id ran_on;
    {
        WriteQueue q(2);
        for (int i = 0; i < 50; ++i)
            q.push([&, i] {
                order.push_back(i);
                ran_on = std::this_thread::get_id();
            });
        q.drain();
        EXPECT_EQ(order.size(), 50u);
        EXPECT_NE(ran_on, std::this_thread::get_id());
    }
    for (int i = 0; i < 50; ++i) EXPECT_EQ(order[i], i);
}

TEST(WriteQueue, TheCallerWaitsWhenTheQueueIsFull) {
    // When push(i) returns, at most `capacity` jobs wait and one runs.
    for (int capacity : {1, 2, 3}) {
        std::atomic<int> done{0};
        WriteQueue q(capacity);
        for (int i = 0; i < 40; ++i) {
            q.push([&] {
                std::this_thread::yield();
                ++done;
            });
            EXPECT_LE(i + 1 - done.load(), capacity + 1) << "capacity " << capacity;
        }
        q.drain();
        EXPECT_EQ(done.load(), 40);
    }
}

TEST(WriteQueue, AFailureReachesTheCallerAndDropsTheLaterJobs) {
    std::atomic<int> ran{0};
    WriteQueue q(2);
    q.push([&] { ++ran; });
    q.push([] { throw std::runtime_error("disk full"); });
    bool caught = false;
    try {
        for (int i = 0; i < 100; ++i) q.push([&] { ++ran; });  // some are queued before the failure is seen
        q.drain();
    } catch (const std::runtime_error& e) {
        caught = true;
        EXPECT_STREQ(e.what(), "disk full");
    }
    EXPECT_TRUE(caught);
    EXPECT_EQ(ran.load(), 1);  // nothing after the failed job ran
    EXPECT_THROW(q.push([] {}), std::runtime_error);  // and the queue stays failed
    EXPECT_EQ(q.close(), nullptr);                     // already reported
}

TEST(WriteQueue, CloseRunsWhatIsQueuedAndHandsBackAnUnreportedFailure) {
    std::atomic<int> ran{0};
    WriteQueue q(3);
    for (int i = 0; i < 3; ++i) q.push([&] { ++ran; });
    q.push([] { throw std::runtime_error("late"); });
    std::exception_ptr failed = q.close();
    EXPECT_EQ(ran.load(), 3);
    ASSERT_NE(failed, nullptr);
    EXPECT_THROW(std::rethrow_exception(failed), std::runtime_error);
}

TEST(WriteQueue, CapacityZeroRunsEachJobAtOnce) {
    WriteQueue q(0);
    std::thread::id ran_on;
    q.push([&] { ran_on = std::this_thread::get_id(); });
    EXPECT_EQ(ran_on, std::this_thread::get_id());
    EXPECT_THROW(q.push([] { throw std::runtime_error("x"); }), std::runtime_error);
}

TEST(WriteQueue, TheThreadEndsWithItsOwnLastActAfterEveryJobAndAfterAFailure) {
    // What the writer thread makes for itself (the preview's GL context) is
    // released on that thread, after the last job, however the queue ends.
    for (bool fail : {false, true}) {
        std::thread::id job_thread, end_thread;
        int jobs_before_end = -1, jobs = 0;
        {
            WriteQueue q(2, [&] {
                end_thread = std::this_thread::get_id();
                jobs_before_end = jobs;
            });
            q.push([&] {
                job_thread = std::this_thread::get_id();
                ++jobs;
                if (fail) throw std::runtime_error("disk full");
            });
            if (!fail) q.push([&] { ++jobs; });
            EXPECT_EQ(q.close() != nullptr, fail);
        }
        EXPECT_EQ(end_thread, job_thread);
        EXPECT_NE(end_thread, std::this_thread::get_id());
        EXPECT_EQ(jobs_before_end, fail ? 1 : 2);
    }
    // Without a thread it runs in close(), on the caller's.
    std::thread::id end_thread;
    int ends = 0;
    {
        WriteQueue q(0, [&] { end_thread = std::this_thread::get_id(), ++ends; });
        q.push([] {});
        q.close();
    }
    EXPECT_EQ(end_thread, std::this_thread::get_id());
    EXPECT_EQ(ends, 1);
}

TEST(WriteQueue, AJobsParallelLoopsStayOnTheWriterThread) {
    // A job's parallel loops run on the writer thread only, never on one of
    // TBB's workers (the simulation's, which its own loop would then wait
    // for, holding up the simulation).
    std::vector<std::thread::id> ids(20000);
    std::thread::id writer;
    {
        WriteQueue q(1);
        q.push([&] {
            writer = std::this_thread::get_id();
            tbb::parallel_for(0, int(ids.size()), [&](int i) {
                ids[size_t(i)] = std::this_thread::get_id();
                std::this_thread::yield();
            });
        });
        q.drain();
    }
    size_t elsewhere = 0;
    for (const std::thread::id& id : ids) elsewhere += id != writer;
    EXPECT_EQ(elsewhere, 0u);
}
