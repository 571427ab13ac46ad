#include "run/write_queue.hpp"

#include "run/run_timings.hpp"

#include <tbb/task_arena.h>

namespace fountain {

WriteQueue::WriteQueue(int capacity, std::function<void()> at_end)
    : capacity_(capacity > 0 ? capacity : 0), at_end_(std::move(at_end)) {
    if (capacity_ > 0) thread_ = std::thread([this] { work(); });
}

WriteQueue::~WriteQueue() { close(); }

void WriteQueue::end() noexcept {
    if (!at_end_) return;
    try {
        at_end_();
    } catch (...) {
    }
    at_end_ = nullptr;
}

void WriteQueue::rethrow_failure() {
    if (!failure_) return;
    reported_ = true;
    std::rethrow_exception(failure_);
}

void WriteQueue::push(std::function<void()> job) {
    if (capacity_ == 0) {
        job();
        return;
    }
    std::unique_lock lock(mutex_);
    {
        ScopedSeconds t(waited_);
        changed_.wait(lock, [&] { return failure_ || int(jobs_.size()) < capacity_; });
    }
    rethrow_failure();
    jobs_.push_back(std::move(job));
    changed_.notify_all();
}

void WriteQueue::drain() {
    if (capacity_ == 0) return;
    std::unique_lock lock(mutex_);
    {
        ScopedSeconds t(waited_);
        changed_.wait(lock, [&] { return failure_ || (jobs_.empty() && !running_); });
    }
    rethrow_failure();
}

double WriteQueue::cpu() {
    std::lock_guard lock(mutex_);
    return cpu_;
}

std::exception_ptr WriteQueue::close() noexcept {
    if (thread_.joinable()) {
        {
            std::lock_guard lock(mutex_);
            closing_ = true;
        }
        changed_.notify_all();
        thread_.join();
    } else {
        end();  // no thread: on the caller's
    }
    std::lock_guard lock(mutex_);
    if (reported_ || !failure_) return nullptr;
    reported_ = true;
    return failure_;
}

void WriteQueue::work() {
    struct End {  // however the loop ends
        WriteQueue& q;
        ~End() { q.end(); }
    } at_end{*this};
    // The jobs' parallel loops (OpenVDB's) stay on this thread: an arena of
    // one slot takes no TBB worker, so a worker of the simulation's never
    // runs a writer's task while the simulation's loop waits for it.
    tbb::task_arena alone(1);
    std::unique_lock lock(mutex_);
    for (;;) {
        changed_.wait(lock, [&] { return closing_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // closing, and nothing left
        std::function<void()> job = std::move(jobs_.front());
        jobs_.pop_front();
        running_ = true;
        lock.unlock();
        changed_.notify_all();  // room for the next job while this one runs
        std::exception_ptr failed;
        const double cpu_before = thread_cpu_seconds();
        try {
            alone.execute([&] { job(); });
        } catch (...) {
            failed = std::current_exception();
        }
        job = nullptr;  // its snapshot goes before the next one is taken
        const double cpu = thread_cpu_seconds() - cpu_before;
        lock.lock();
        cpu_ += cpu;
        running_ = false;
        if (failed) {
            failure_ = failed;
            jobs_.clear();
        }
        changed_.notify_all();
        if (failure_) return;
    }
}

}  // namespace fountain
