// Jobs run in order on one thread beside the caller: the output writer of
// an OutputRun. The queue is bounded, so a caller that runs ahead waits
// (memory stays bounded by `capacity` jobs plus the one running). A job
// that throws ends the queue: the jobs after it are dropped, and the
// exception comes out of the caller's next push() or drain(). The thread's
// last act, however it ends, is `at_end` (what it set up for itself, such
// as a GL context, is released on the thread that made it).
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace fountain {

class WriteQueue {
public:
    // capacity 0: no thread, push() runs each job at once and close() runs
    // at_end. at_end must not throw (an exception from it is dropped).
    explicit WriteQueue(int capacity, std::function<void()> at_end = {});
    ~WriteQueue();  // close()
    WriteQueue(const WriteQueue&) = delete;
    WriteQueue& operator=(const WriteQueue&) = delete;

    // Waits while `capacity` jobs are queued, then queues the job. Rethrows
    // a failed job's exception instead (the job is not queued).
    void push(std::function<void()> job);
    // Waits until every job pushed so far has run; rethrows a failure.
    void drain();
    // Runs what is queued (unless a job failed) and ends the thread; the
    // exception of a failed job that push()/drain() did not rethrow, if any.
    std::exception_ptr close() noexcept;
    // Seconds the caller waited in push() and drain().
    double waited() const { return waited_; }
    int capacity() const { return capacity_; }
    // CPU seconds of the writer thread in the jobs so far (0 without a thread).
    double cpu();

private:
    void work();
    void rethrow_failure();  // with the lock held
    void end() noexcept;      // runs at_end_ once

    const int capacity_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<std::function<void()>> jobs_;
    bool running_ = false, closing_ = false, reported_ = false;
    std::exception_ptr failure_;
    std::function<void()> at_end_;
    double waited_ = 0, cpu_ = 0;
    std::thread thread_;
};

}  // namespace fountain
