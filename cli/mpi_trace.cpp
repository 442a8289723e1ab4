// `geotrace trace` under MPI (mpi_trace.h): the protocol.
//
// Messages, on two communicators so that an answer to a request for work is never confused with
// a chunk: on `work`, a rank's ask (one int) and rank 0's answer (the range of jobs, empty when
// all are handed out); on `data`, a chunk's header (its range and the sizes of its buffers) sent
// synchronously, so it completes only when rank 0 is ready for that chunk, then its bytes. Rank 0
// knows which rank holds the next chunk in job order and receives exactly that one; messages
// between two ranks arrive in the order sent, and every rank's chunks are in job order, so the
// next header from that rank is the next chunk. Four messages per chunk, and one ask per rank at
// the end.
#include "mpi_trace.h"

#include <mpi.h>
#include <tbb/info.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <ostream>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "geotrace/mesh/errors.h"
#include "mpi_job.h"

namespace geotrace::cli {

namespace {

enum Tag : int { kAsk = 1, kRange = 2, kHeader = 3, kPayload = 4 };
// MPI counts are ints: a chunk's bytes go in pieces of at most 1 GiB.
constexpr std::size_t kMaxPieceBytes = std::size_t(1) << 30;
// As trace_batch (engine/src/batch.cpp): chunks of at most 16 paths, at least 64 per thread of
// the whole job, so that the balance stays dynamic to the end.
constexpr std::size_t kMaxChunkPaths = 16;
constexpr std::size_t kChunksPerThread = 64;
// Chunks a rank may have traced and queued for rank 0 (ChunkSender), per thread: as many as the
// pipeline keeps in flight (engine/src/batch.cpp).
constexpr std::size_t kQueuedChunksPerThread = 4;
// Rank 0's serving thread and every rank's sending thread share the cores of the tracing threads,
// and Open MPI's blocking calls spin: they poll instead, and sleep between polls once nothing has
// come for a while (with `mpirun -np 2` bound to one core per rank, spinning took 2.8 s of rank
// 0's 3.1 s core; busy, they never sleep).
constexpr int kPollsBeforeSleeping = 100;
constexpr auto kIdleSleep = std::chrono::microseconds(50);
// Set to print the messages and bytes rank 0 exchanged (bench/bench_mpi.py reads them).
constexpr const char* kStatsVariable = "GEOTRACE_MPI_STATS";

// A chunk's buffers: the points' (one text, or one per npy file), the summary's, then each path's
// Mark. Words of a header: the chunk's first job, its paths, then the size of every buffer.
class Layout {
 public:
  explicit Layout(const ShardedOutput& o)
      : point_buffers_(!o.points ? 0 : o.format == OutputFormat::npy ? NpyFormatter::buffers() : 1) {}
  std::size_t point_buffers() const { return point_buffers_; }
  std::size_t summary() const { return point_buffers_; }
  std::size_t marks() const { return point_buffers_ + 1; }
  std::size_t count() const { return point_buffers_ + 2; }
  std::size_t header_words() const { return 2 + count(); }

 private:
  std::size_t point_buffers_;
};

// What rank 0 needs to complete a path's bytes: its points, and where its text ends in the
// chunk's first buffer (OBJ: its vertices, before which rank 0 puts the polyline). The ranks of
// one job share a byte order (a cluster's nodes are alike).
struct Mark {
  std::uint64_t points, text_end;
};

// A path's bytes on the rank that traced it: trace.cpp's PathSinks::format, except that an OBJ
// path is only its vertices and npy offsets count from the chunk's first point.
class ShardFormatter {
 public:
  explicit ShardFormatter(const ShardedOutput& o)
      : layout_(o), out_(o), text_(o.format == OutputFormat::npy ? OutputFormat::json : o.format, o.info),
        npy_(o.info.with_surface_points, o.info.with_tangents) {}

  void format(const BatchPosition& at, const BatchJob& j, const GeodesicPath& path, std::span<std::string> bytes) const {
    if (out_.points) {
      if (out_.format == OutputFormat::npy)
        npy_.format(bytes.first(layout_.point_buffers()), at, j, path);
      else if (out_.format == OutputFormat::obj)
        append_obj_vertices(bytes[0], path);
      else
        text_.append(bytes[0], at, j, path);
    }
    if (out_.summary) SummaryFormatter::append(bytes[layout_.summary()], j, path);
    const Mark mark{path.points.size(), out_.points ? bytes[0].size() : 0};
    bytes[layout_.marks()].append(reinterpret_cast<const char*>(&mark), sizeof mark);
  }

 private:
  Layout layout_;
  const ShardedOutput& out_;
  PathFormatter text_;
  NpyFormatter npy_;
};

// The two communicators of the batch (duplicates of the world's, freed at the end).
struct Channels {
  MPI_Comm work = MPI_COMM_NULL, data = MPI_COMM_NULL;
  Channels() {
    MPI_Comm_dup(MPI_COMM_WORLD, &work);
    MPI_Comm_dup(MPI_COMM_WORLD, &data);
  }
  ~Channels() {
    MPI_Comm_free(&work);
    MPI_Comm_free(&data);
  }
  Channels(const Channels&) = delete;
  Channels& operator=(const Channels&) = delete;
};

// A rank's next chunk, asked of rank 0 (the pipeline's hand-out stage).
JobRange ask_for_work(MPI_Comm work) {
  int nothing = 0;
  MPI_Send(&nothing, 1, MPI_INT, 0, kAsk, work);
  std::uint64_t range[2];
  MPI_Recv(range, 2, MPI_UINT64_T, 0, kRange, work, MPI_STATUS_IGNORE);
  return {std::size_t(range[0]), std::size_t(range[1])};
}

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// MPI_Waitany without spinning (kIdleSleep): the index of the request that completed.
int wait_any(int count, MPI_Request* requests, MPI_Status* status) {
  for (int polls = 0;; ++polls) {
    int which = MPI_UNDEFINED, done = 0;
    MPI_Testany(count, requests, &which, &done, status);
    if (done) return which;
    if (polls >= kPollsBeforeSleeping) std::this_thread::sleep_for(kIdleSleep);
  }
}

void send_bytes(const std::string& bytes, int to, MPI_Comm comm) {
  for (std::size_t at = 0; at < bytes.size(); at += kMaxPieceBytes) {
    MPI_Request piece;
    MPI_Isend(bytes.data() + at, int(std::min(kMaxPieceBytes, bytes.size() - at)), MPI_BYTE, to, kPayload, comm,
              &piece);
    wait_any(1, &piece, MPI_STATUS_IGNORE);
  }
}

void receive_bytes(std::string& bytes, int from, MPI_Comm comm) {
  for (std::size_t at = 0; at < bytes.size(); at += kMaxPieceBytes) {
    MPI_Request piece;
    MPI_Irecv(bytes.data() + at, int(std::min(kMaxPieceBytes, bytes.size() - at)), MPI_BYTE, from, kPayload, comm,
              &piece);
    wait_any(1, &piece, MPI_STATUS_IGNORE);
  }
}

// A rank's chunks on their way to rank 0: the pipeline's write stage queues a copy and goes on
// tracing, a thread of its own sends them in order. Sent from the write stage itself, a rank
// whose chunk rank 0 did not want yet stood still (with one thread per rank, 2 ranks took 1.5 to
// 1.7 times one process's time after the launch). At most `capacity` chunks wait, so memory stays
// bounded; the queue's copies keep their capacity from chunk to chunk.
class ChunkSender {
 public:
  ChunkSender(MPI_Comm data, std::size_t capacity) : data_(data), capacity_(capacity), thread_([this] { run(); }) {}
  ~ChunkSender() { finish(); }  // after a failure the job is aborted before this runs (or_fail_run)
  ChunkSender(const ChunkSender&) = delete;
  ChunkSender& operator=(const ChunkSender&) = delete;

  // Waits while `capacity` chunks are queued.
  void send(const BatchChunk& chunk) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return queue_.size() < capacity_; });
    Message m = take_spare();
    lock.unlock();
    m.header.assign({chunk.first, chunk.jobs.size()});
    m.payload.clear();
    for (const std::string& b : chunk.bytes) {
      m.header.push_back(b.size());
      m.payload += b;
    }
    lock.lock();
    queue_.push_back(std::move(m));
    changed_.notify_all();
  }

  // Once the pipeline is done: returns when every chunk is sent.
  void finish() {
    {
      const std::lock_guard lock(mutex_);
      done_ = true;
      changed_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }

 private:
  struct Message {
    std::vector<std::uint64_t> header;
    std::string payload;
  };

  Message take_spare() {
    if (spare_.empty()) return {};
    Message m = std::move(spare_.back());
    spare_.pop_back();
    return m;
  }

  // The header goes synchronously: it completes when rank 0 is ready for this chunk.
  void run() {
    try {
      for (;;) {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return !queue_.empty() || done_; });
        if (queue_.empty()) return;
        Message& m = queue_.front();
        lock.unlock();
        MPI_Request request;
        MPI_Issend(m.header.data(), int(m.header.size()), MPI_UINT64_T, 0, kHeader, data_, &request);
        wait_any(1, &request, MPI_STATUS_IGNORE);
        send_bytes(m.payload, 0, data_);
        lock.lock();
        spare_.push_back(std::move(queue_.front()));
        queue_.pop_front();
        changed_.notify_all();
      }
    } catch (...) {
      mpi::fail_run_with_current_exception();
    }
  }

  MPI_Comm data_;
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Message> queue_;  // in job order, the front being sent
  std::vector<Message> spare_;
  bool done_ = false;
  std::thread thread_;  // last: starts once the rest is made
};

// Rank 0's serving loop: hands out chunks in job order as ranks ask, receives the chunks in job
// order and writes them.
class Collector {
 public:
  Collector(std::size_t count, std::size_t chunk_paths, const Layout& layout, const ShardedOutput& out,
            const Channels& channels)
      : count_(count), chunk_paths_(chunk_paths), layout_(layout), out_(out), channels_(channels),
        header_(layout.header_words()), buffers_(layout.count()) {}

  // Until every chunk is written and every rank has been told there is no more.
  void run() {
    MPI_Request pending[2] = {MPI_REQUEST_NULL, MPI_REQUEST_NULL};  // an ask; the next chunk's header
    int ask = 0;
    MPI_Irecv(&ask, 1, MPI_INT, MPI_ANY_SOURCE, kAsk, channels_.work, &pending[0]);
    while (stopped_ < mpi::size() || !handed_.empty()) {
      if (pending[1] == MPI_REQUEST_NULL && !handed_.empty())
        MPI_Irecv(header_.data(), int(header_.size()), MPI_UINT64_T, handed_.front().rank, kHeader, channels_.data,
                  &pending[1]);
      MPI_Status status;
      const int which = wait_any(2, pending, &status);
      const double served = thread_cpu_seconds();
      if (which == 0) {
        answer(status.MPI_SOURCE);
        if (stopped_ < mpi::size()) MPI_Irecv(&ask, 1, MPI_INT, MPI_ANY_SOURCE, kAsk, channels_.work, &pending[0]);
      } else {
        write_next();
      }
      serving_seconds_ += thread_cpu_seconds() - served;
    }
    if (std::getenv(kStatsVariable))
      std::fprintf(stderr, "geotrace: mpi: ranks %d chunks %zu messages %zu bytes %zu serving_s %.6f\n", mpi::size(),
                   chunks_, messages_, bytes_, serving_seconds_);
  }

 private:
  struct Handed {
    JobRange range;
    int rank;
  };

  void answer(int rank) {
    const JobRange range{next_, std::min(count_, next_ + chunk_paths_)};
    next_ = range.end;
    if (range.first == range.end)
      ++stopped_;
    else
      handed_.push_back({range, rank});
    const std::uint64_t reply[2] = {range.first, range.end};
    MPI_Send(reply, 2, MPI_UINT64_T, rank, kRange, channels_.work);
    messages_ += 2;
    bytes_ += sizeof(int) + sizeof reply;
  }

  void write_next() {
    const Handed h = handed_.front();
    handed_.pop_front();
    if (header_[0] != h.range.first || header_[1] != h.range.end - h.range.first)
      throw std::logic_error("mpi: chunk " + std::to_string(h.range.first) + " arrived out of order");
    std::size_t total = 0;
    for (std::size_t b = 0; b < buffers_.size(); ++b) total += header_[2 + b];
    payload_.resize(total);
    receive_bytes(payload_, h.rank, channels_.data);
    for (std::size_t b = 0, at = 0; b < buffers_.size(); at += header_[2 + b], ++b)
      buffers_[b].assign(payload_, at, header_[2 + b]);
    marks_.resize(buffers_[layout_.marks()].size() / sizeof(Mark));
    std::memcpy(marks_.data(), buffers_[layout_.marks()].data(), marks_.size() * sizeof(Mark));
    write_chunk();
    if (out_.progress) out_.progress->update(h.range.end);
    ++chunks_;
    messages_ += 1 + (total + kMaxPieceBytes - 1) / kMaxPieceBytes;
    bytes_ += header_.size() * sizeof(std::uint64_t) + total;
  }

  void write_chunk() {
    std::uint64_t points = 0;
    for (const Mark& m : marks_) points += m.points;
    if (out_.points_out) write_text(*out_.points_out);
    if (out_.arrays) {
      const std::span<std::string> arrays = std::span(buffers_).first(layout_.point_buffers());
      NpyFormatter::shift_offsets(arrays, points_before_);
      out_.arrays->write(arrays);
    }
    if (out_.summary_out) put(*out_.summary_out, buffers_[layout_.summary()]);
    points_before_ += points;
    if ((out_.points_out && !*out_.points_out) || (out_.summary_out && !*out_.summary_out))
      throw InputError("write failed");
  }

  // The chunk's text; OBJ paths get their polylines, numbered after every earlier point.
  void write_text(std::ostream& out) {
    const std::string& text = buffers_[0];
    if (out_.format != OutputFormat::obj) return put(out, text);
    std::uint64_t start = 0, first_point = points_before_;
    for (const Mark& m : marks_) {
      out.write(text.data() + start, std::streamsize(m.text_end - start));
      polyline_.clear();
      append_obj_polyline(polyline_, first_point, m.points);
      put(out, polyline_);
      start = m.text_end;
      first_point += m.points;
    }
  }

  static void put(std::ostream& out, const std::string& bytes) { out.write(bytes.data(), std::streamsize(bytes.size())); }

  std::size_t count_, chunk_paths_;
  Layout layout_;
  const ShardedOutput& out_;
  const Channels& channels_;
  std::size_t next_ = 0;  // the first job not handed out
  int stopped_ = 0;       // ranks told there is no more
  std::deque<Handed> handed_;  // handed out, not yet written, in job order
  std::uint64_t points_before_ = 0;  // the points of every chunk written
  std::vector<std::uint64_t> header_;
  std::string payload_, polyline_;
  std::vector<std::string> buffers_;
  std::vector<Mark> marks_;
  // For kStatsVariable: what was exchanged, and the processor time rank 0's serving thread spent
  // answering, receiving and writing chunks (not its sleeps while it waited).
  std::size_t chunks_ = 0, messages_ = 0, bytes_ = 0;
  double serving_seconds_ = 0.0;
};

void write_heads(const ShardedOutput& out) {
  if (out.points_out) *out.points_out << PathFormatter(out.format, out.info).head();
  if (out.summary_out) *out.summary_out << SummaryFormatter::head();
}

void write_tails(const ShardedOutput& out) {
  if (out.points_out) *out.points_out << PathFormatter(out.format, out.info).tail();
  if (out.arrays) out.arrays->finish();
}

// Calls `work`; an exception from it ends the job (fail_run) where it is thrown, before the stack
// unwinds past threads that would wait forever for ranks that will never answer.
template <class Work>
void or_fail_run(const Work& work) {
  try {
    work();
  } catch (...) {
    mpi::fail_run_with_current_exception();
  }
}

}  // namespace

void trace_sharded(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                   const BatchOptions& options, const ShardedOutput& output) {
  mpi::agree_to_start();
  const Channels channels;
  const Layout layout(output);
  const ShardFormatter formatter(output);
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  ChunkSender sender(channels.data, std::size_t(threads) * kQueuedChunksPerThread);
  BatchOutput batch;
  batch.buffers = layout.count();
  batch.format = [&](const BatchPosition& at, const BatchJob& j, const GeodesicPath& path,
                     std::span<std::string> bytes) { formatter.format(at, j, path, bytes); };
  batch.write = [&](BatchChunk& chunk) { sender.send(chunk); };
  const auto trace_share = [&] {
    or_fail_run([&] {
      trace_batch_chunks(model, [&] { return ask_for_work(channels.work); }, job, options, batch);
      sender.finish();
    });
  };
  if (!mpi::is_root()) {
    trace_share();
  } else {
    const std::size_t chunk_paths = std::clamp<std::size_t>(
        count / (std::size_t(mpi::size()) * std::size_t(threads) * kChunksPerThread), 1, kMaxChunkPaths);
    std::thread tracing(trace_share);
    or_fail_run([&] {
      write_heads(output);
      Collector(count, chunk_paths, layout, output, channels).run();
    });
    tracing.join();
  }
  MPI_Barrier(MPI_COMM_WORLD);  // every rank is done: only now may the output replace anything
  if (mpi::is_root()) or_fail_run([&] { write_tails(output); });
}

}  // namespace geotrace::cli
