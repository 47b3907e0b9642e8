// SPDX-License-Identifier: MIT
// WorkerThread: one persistent helper thread for fork-join work inside a frame. run(f) calls
// f(1) on the helper and f(0) on the caller, and returns when both are done. The thread starts
// with the object and is joined by its destructor; run() allocates nothing, so it is fit for the
// steady-state frame. An exception thrown by f(1) is rethrown by run() on the caller's thread.
// Opt-in (asee::parallel links the platform's threads): nothing in the core headers uses it.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>

namespace asee {

class WorkerThread {
 public:
  WorkerThread() : thread_([this] { loop(); }) {}
  ~WorkerThread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    posted_cv_.notify_one();
    thread_.join();
  }
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  /// Runs f(1) on the helper thread and f(0) on this one; returns when both have returned.
  /// Not reentrant: one run() at a time per WorkerThread.
  template <class F>
  void run(F& f) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_ = &call<F>;
      arg_ = &f;
      ++posted_;
    }
    posted_cv_.notify_one();
    std::exception_ptr mine;
    try {
      f(0);
    } catch (...) {
      mine = std::current_exception();
    }
    std::exception_ptr theirs;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_cv_.wait(lock, [this] { return done_ == posted_; });
      theirs = error_;
      error_ = nullptr;
    }
    if (mine) std::rethrow_exception(mine);
    if (theirs) std::rethrow_exception(theirs);
  }

 private:
  template <class F>
  static void call(void* f) {
    (*static_cast<F*>(f))(1);
  }

  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      posted_cv_.wait(lock, [this] { return quit_ || posted_ != done_; });
      if (posted_ == done_) return;  // quit, nothing pending
      void (*task)(void*) = task_;
      void* arg = arg_;
      lock.unlock();
      std::exception_ptr error;
      try {
        task(arg);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      error_ = error;
      done_ = posted_;
      done_cv_.notify_one();
    }
  }

  std::mutex mutex_;
  std::condition_variable posted_cv_, done_cv_;
  void (*task_)(void*) = nullptr;
  void* arg_ = nullptr;
  std::uint64_t posted_ = 0, done_ = 0;  // tasks posted and finished
  std::exception_ptr error_;
  bool quit_ = false;
  std::thread thread_;  // last: it starts once everything above exists
};

}  // namespace asee
