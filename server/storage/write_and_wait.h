#pragma once

// A write waited for by a thread of its own, never a worker or an I/O thread: the CLI's start,
// the Slurm watcher, tests. The writer's one way to tell a result is a completion handler
// posted to the caller's executor (writer.h); here that executor is an io_context of the
// calling thread, which the thread runs until the handler has run. Never call these on the
// writer thread (from inside a submitted job).

#include <cstdint>
#include <exception>
#include <optional>
#include <type_traits>
#include <utility>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include "server/storage/writer.h"

namespace guk::storage {

// fn(store) on the writer thread; its result once the batch has committed, or what it threw.
template <class F>
auto SubmitAndWait(StoreWriter& writer, F fn) -> std::invoke_result_t<F&, Store&> {
  using R = std::invoke_result_t<F&, Store&>;
  boost::asio::io_context here;
  auto work = boost::asio::make_work_guard(here);  // run() returns once the handler has run
  std::exception_ptr failure;
  if constexpr (std::is_void_v<R>) {
    writer.Submit(std::move(fn), here.get_executor(), [&](std::exception_ptr error) {
      failure = error;
      work.reset();
    });
    here.run();
    if (failure) std::rethrow_exception(failure);
  } else {
    std::optional<R> result;
    writer.Submit(std::move(fn), here.get_executor(), [&](std::exception_ptr error, R value) {
      failure = error;
      result.emplace(std::move(value));
      work.reset();
    });
    here.run();
    if (failure) std::rethrow_exception(failure);
    return std::move(*result);
  }
}

// StoreWriter::DeleteRun: whether there was such a run, once it is hidden from every read.
inline bool DeleteRunAndWait(StoreWriter& writer, std::int64_t run_id) {
  boost::asio::io_context here;
  auto work = boost::asio::make_work_guard(here);
  std::exception_ptr failure;
  bool deleted = false;
  writer.DeleteRun(run_id, here.get_executor(), [&](std::exception_ptr error, bool found) {
    failure = error;
    deleted = found;
    work.reset();
  });
  here.run();
  if (failure) std::rethrow_exception(failure);
  return deleted;
}

}  // namespace guk::storage
