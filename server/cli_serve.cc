// `guk serve`: the database (created with its folder), the run manager, the blocking pool and
// the I/O threads; SIGINT/SIGTERM stop it cleanly, with every write flushed.

#include <csignal>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include <boost/asio/signal_set.hpp>

#include "server/api/api.h"
#include "server/cli.h"
#include "server/http/listener.h"
#include "server/request_log.h"
#include "server/runs/run_manager.h"
#include "server/serve_options.h"
#include "server/storage/retention.h"
#include "server/storage/write_and_wait.h"
#include "server/storage/writer.h"
#include "server/sweeps/slurm_executor.h"

namespace guk::cli {

namespace {

using http::net::ip::tcp;
namespace net = http::net;

std::optional<tcp::endpoint> Resolve(net::io_context& ioc, const std::string& host,
                                     unsigned short port) {
  boost::system::error_code ec;
  const auto address = net::ip::make_address(host, ec);
  if (!ec) return tcp::endpoint(address, port);
  tcp::resolver resolver(ioc);
  const auto results = resolver.resolve(host, std::to_string(port), ec);
  if (ec || results.empty()) return std::nullopt;
  return results.begin()->endpoint();
}

std::string Url(const tcp::endpoint& endpoint) {
  const std::string address = endpoint.address().to_string();
  const std::string host = endpoint.address().is_v6() ? "[" + address + "]" : address;
  return "http://" + host + ":" + std::to_string(endpoint.port()) + "/";
}

// Retention (--retain-runs, --retain-days): at start and then every kRetentionPeriod, on the
// blocking pool: the deletions as one job of the writer, then, in its completion handler on the
// pool, the space given back.
constexpr std::chrono::minutes kRetentionPeriod{10};

void ScheduleRetention(net::steady_timer& timer, net::thread_pool& pool,
                       storage::StoreWriter& writer, const ServeOptions& options) {
  timer.async_wait([&timer, &pool, &writer, &options](const boost::system::error_code& ec) {
    if (ec) return;  // cancelled: the server stops
    net::post(pool, [&pool, &writer, &options] {
      const storage::RetentionPolicy policy{options.retain_runs, options.retain_days};
      const auto failed = [](const std::string& why) { log::Message("retention failed: " + why); };
      try {
        writer.Submit(
            [policy, &writer](storage::Store& s) {
              return DeleteExpiredRuns(s, policy, "now", &writer);
            },
            pool.get_executor(),
            [&options, failed](std::exception_ptr error, std::int64_t deleted) {
              try {
                if (error) std::rethrow_exception(error);
                if (deleted == 0) return;
                const std::int64_t freed = storage::ReclaimSpace(options.db);
                log::Message("retention: deleted " + std::to_string(deleted) +
                             " finished run(s), " + std::to_string(freed) + " page(s) given back");
              } catch (const std::exception& e) {
                failed(e.what());
              }
            });
      } catch (const std::exception& e) {
        failed(e.what());
      }
    });
    timer.expires_after(kRetentionPeriod);
    ScheduleRetention(timer, pool, writer, options);
  });
}

// Runs the I/O context until it is stopped. A handler that throws is a bug, but it must not end
// the server for every other user: the error is logged and the thread goes back to serving.
void RunIo(net::io_context& ioc) {
  for (;;) {
    try {
      ioc.run();
      return;
    } catch (const std::exception& e) {
      std::cerr << "guk serve: an I/O handler failed: " << e.what() << '\n';
    } catch (...) {
      std::cerr << "guk serve: an I/O handler failed\n";
    }
  }
}

// A server, its parts in the order Open and Start make them. ShutDown ends them in the reverse
// order; after a start that failed part-way, the destructor ends the ones made the same way.
struct Server {
  std::unique_ptr<storage::StoreWriter> writer;
  std::unique_ptr<sweeps::SlurmExecutor> slurm;
  std::optional<runs::RunManager> manager;
  std::optional<api::Api> api;
  std::optional<net::thread_pool> pool;
  std::optional<net::io_context> ioc;
  std::shared_ptr<const http::SharedState> state;
  std::shared_ptr<http::Listener> listener;
  std::optional<net::steady_timer> retention;
  // Installed until ShutDown has flushed the writes: a second SIGINT does not cut it short.
  std::optional<net::signal_set> signals;
};

// The database file (its folder made on first start) and its writer, with the runs the last
// server left unfinished marked interrupted. False after saying why the file cannot be opened.
bool Open(Server& server, const ServeOptions& options) {
  std::error_code fs_error;
  const std::filesystem::path db_path(options.db);
  if (db_path.has_parent_path())
    std::filesystem::create_directories(db_path.parent_path(), fs_error);
  try {
    storage::WriterOptions writer_options;
    writer_options.on_error = [](const std::string& message) {
      log::Message("storage: " + message);
    };
    writer_options.max_db_bytes = options.max_db_bytes;
    writer_options.store.max_events_per_run = options.max_events_per_run;
    server.writer = std::make_unique<storage::StoreWriter>(options.db, writer_options);
  } catch (const std::exception& e) {
    std::cerr << "error: cannot open the database " << options.db << ": " << e.what() << '\n';
    return false;
  }
  std::int64_t interrupted = 0;
  try {
    // Beyond --max-db-bytes if need be: each run's row is rewritten, a bounded write, and a
    // run must not stay `running` when no server runs it.
    interrupted =
        storage::SubmitAndWait(*server.writer, [max = options.max_db_bytes](storage::Store& s) {
          s.LimitBytes(0);
          try {
            const std::int64_t n = s.MarkInterrupted();
            s.LimitBytes(max);
            return n;
          } catch (...) {
            s.LimitBytes(max);  // the quota holds whatever happened
            throw;
          }
        });
  } catch (const storage::DbError& e) {
    // A full database must not keep the server from starting: DELETE is how room is made.
    if (!e.storage_fault()) throw;
    std::cerr << "guk serve: warning: cannot mark the runs the last server left unfinished as "
                 "interrupted ("
              << e.reason() << "); the next start tries again\n";
  }
  if (interrupted > 0) {
    std::cout << "guk serve: " << interrupted
              << " run(s) left unfinished by the last server are now interrupted\n";
  }
  return true;
}

// The Slurm executor (with --slurm-spool), the run manager, the API, the blocking pool and the
// listener; then the request log, retention and the signals that stop the server. False after
// saying why it cannot listen.
bool Start(Server& server, const ServeOptions& options) {
  storage::StoreWriter& writer = *server.writer;
  if (!options.slurm_spool.empty()) {
    std::error_code fs_error;
    std::filesystem::create_directories(options.slurm_spool, fs_error);
    sweeps::SlurmSettings settings{std::filesystem::absolute(options.slurm_spool).string(),
                                   options.slurm_max_parallel,
                                   sweeps::SplitOptions(options.slurm_options),
                                   "",
                                   {options.max_body, options.max_json_depth}};
    server.slurm = std::make_unique<sweeps::SlurmExecutor>(std::move(settings), writer);
    std::cout << "guk serve: Slurm sweeps spool in " << options.slurm_spool << '\n';
  }

  runs::ManagerOptions run_options;
  run_options.workers = options.workers;
  run_options.max_queued = options.max_queued;
  run_options.max_live_runs = options.max_live_runs;
  run_options.run.max_frame_seconds = options.max_frame_seconds;
  run_options.run.live_idle_timeout = options.live_idle_timeout;
  run_options.run.max_events = options.max_events_per_run;
  server.manager.emplace(run_options, writer);
  server.api.emplace(api::ApiContext{
      options.db, &writer, &*server.manager, options.limits, options.max_json_depth,
      options.max_sample_rows, server.slurm.get(), options.max_run_bytes, options.max_db_bytes});
  server.pool.emplace(static_cast<std::size_t>(options.blocking_threads));

  net::io_context& ioc = server.ioc.emplace(options.io_threads);
  server.state = std::make_shared<const http::SharedState>(options, *server.api, *server.pool);
  const auto endpoint = Resolve(ioc, options.host, options.port);
  if (!endpoint) {
    std::cerr << "error: cannot resolve --host " << options.host << '\n';
    return false;
  }
  try {
    server.listener = std::make_shared<http::Listener>(ioc, *endpoint, server.state);
  } catch (const std::exception& e) {
    std::cerr << "error: cannot listen on " << options.host << ":" << options.port << ": "
              << e.what() << '\n';
    return false;
  }
  server.listener->Run();
  if (!server.listener->local_endpoint().address().is_loopback() && options.token.empty()) {
    std::cerr << "guk serve: warning: listening on " << options.host
              << ", which is not a loopback address, without a token: anyone who can reach it "
                 "can create and delete runs; set --token or GUK_TOKEN\n";
  }
  if (!server.state->files.available()) {
    std::cout << "guk serve: no web root at " << options.web << " (only the API is served)\n";
  }
  std::cout << "guk serve: listening on " << Url(server.listener->local_endpoint()) << std::endl;

  log::SetFormat(options.log_format);
  log::Enable(true);
  net::steady_timer& retention = server.retention.emplace(ioc);
  if (storage::RetentionPolicy{options.retain_runs, options.retain_days}.active()) {
    retention.expires_after(std::chrono::seconds(0));
    ScheduleRetention(retention, *server.pool, writer, options);
  }

  net::signal_set& signals = server.signals.emplace(ioc, SIGINT, SIGTERM);
  signals.async_wait([&ioc](const boost::system::error_code&, int) { ioc.stop(); });
  return true;
}

// Serves on --io-threads threads until SIGINT or SIGTERM stops the I/O context.
void RunUntilStopped(Server& server, const ServeOptions& options) {
  net::io_context& ioc = *server.ioc;
  std::vector<std::thread> threads;
  for (int k = 1; k < options.io_threads; ++k) threads.emplace_back([&ioc] { RunIo(ioc); });
  RunIo(ioc);
  for (std::thread& thread : threads) thread.join();
}

// Runs still going end `interrupted`, the pool finishes what it has and every write is
// flushed; then the parts go in the reverse order of their start.
void ShutDown(Server& server) {
  std::cout << "guk serve: stopping" << std::endl;
  server.manager->Shutdown();
  server.pool->join();
  // Writes whose completion a connection waits for end now, while the I/O context they
  // post their answer to still exists.
  server.writer->Flush();
  server.signals.reset();
  server.retention.reset();
  server.listener.reset();
  server.state.reset();
  server.ioc.reset();
  server.slurm.reset();   // its watcher writes through the writer: stop it first
  server.writer.reset();  // flushes every queued write
}

}  // namespace

int ServeCommand(const ServeOptions& options) {
  if (options.check_config) {
    std::cout << DescribeServeOptions(options);
    return kExitOk;
  }
  // A reader of stdout or stderr that goes away (a closed pipe, `guk serve | head`) must not
  // kill the server with SIGPIPE on its next line: it would skip the shutdown below, which
  // ends the runs and flushes the database. The write fails instead (sockets already send
  // with MSG_NOSIGNAL).
  std::signal(SIGPIPE, SIG_IGN);

  Server server;
  if (!Open(server, options)) return kExitBadInput;
  if (!Start(server, options)) return kExitBadInput;
  RunUntilStopped(server, options);
  ShutDown(server);
  return kExitOk;
}

}  // namespace guk::cli
