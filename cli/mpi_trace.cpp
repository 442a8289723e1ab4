// `geotrace trace` under MPI (mpi_trace.h): claims, windows of claims, MPI-IO.
//
// Claims. One 64-bit word in rank 0's MPI window counts the claims made (high kClaimBits bits) and
// the jobs handed out (the rest); a rank claims `n` jobs with one MPI_Fetch_and_op adding
// (1 << kJobBits) + n, so it learns at once its claim's number and its jobs. Claim numbers follow
// job order, and a rank's claims come in increasing order. Every rank makes exactly one claim that
// finds no job left, its last.
//
// Windows. Claims kClaimsPerRankPerWindow x ranks in a row form a window. A rank contributes to
// window w once it has claimed past it and its own claims in it are traced: each of its claims'
// byte counts (per output buffer) and point count at the claim's slot, and whether it is done
// with the batch. A sum over the ranks (MPI_Iallreduce, nonblocking, windows in order) gives every
// rank every claim's counts, hence every claim's offsets in every file: each rank writes its own
// claims there with MPI_File_write_at and drops them. OBJ vertex numbers depend on the points of
// everything earlier, and the polylines' bytes on their digits: OBJ windows take a second sum, of
// the claims' texts once numbered, on a communicator of its own (collectives on one communicator
// must come in one order on every rank). The batch is over at the first window in which every
// rank was done.
//
// Waiting sleeps: Open MPI's blocking calls spin, so a rank that must wait (a window it holds
// claims of is not yet summed and it is kWindowsAhead windows ahead; the end) tests and sleeps.
#include "mpi_trace.h"

#include <mpi.h>
#include <tbb/info.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "geotrace/formats/atomic_file.h"
#include "geotrace/formats/npy_writer.h"
#include "geotrace/mesh/errors.h"
#include "mpi_job.h"

namespace geotrace::cli {

namespace {

namespace fs = std::filesystem;

// The counter's word: claims made above kJobBits, jobs handed out below. A batch has fewer than
// kMaxJobs jobs, so the jobs of the ranks' last claims (past the end) cannot carry into the claims.
constexpr int kJobBits = 36;
constexpr std::uint64_t kJobMask = (std::uint64_t(1) << kJobBits) - 1;
constexpr std::uint64_t kMaxJobs = std::uint64_t(1) << (kJobBits - 1);
// The pipeline's chunks within a claim: as trace_batch's (engine/src/batch.cpp), at most 16 paths,
// at least 4 per thread of the rank, so that its threads share a claim evenly.
constexpr std::size_t kChunkPaths = 16;
constexpr std::size_t kChunksPerThread = 4;
// A claim's size: guided self-scheduling, the jobs left over kGuidedDivisor x ranks, so that the
// claims shrink towards the end and the ranks finish together; at most kClaimSeconds of the rank's
// measured time per path (claims keep coming, windows keep closing) and kClaimBytesPerThread of
// its measured output per path (memory); the first claim, before anything is measured,
// kFirstClaimPathsPerThread paths per thread.
constexpr std::size_t kGuidedDivisor = 2;
constexpr double kClaimSeconds = 0.25;
constexpr double kClaimBytesPerThread = 4.0 * (1 << 20);
constexpr std::size_t kFirstClaimPathsPerThread = 16;
// Windows: the claims they hold, and how far a rank may claim ahead of the oldest window it has
// not written. A rank holds at most about (kWindowsAhead + 1) x kClaimsPerRankPerWindow claims.
constexpr std::size_t kClaimsPerRankPerWindow = 4;
constexpr std::uint64_t kWindowsAhead = 3;
// A waiting rank tests, then sleeps between tests, longer and longer up to kMaxSleep.
constexpr int kTestsBeforeSleeping = 50;
constexpr auto kFirstSleep = std::chrono::microseconds(20);
constexpr auto kMaxSleep = std::chrono::microseconds(1000);
// The write stage tests the oldest posted window at most this often.
constexpr auto kTestInterval = std::chrono::microseconds(200);
// MPI counts are ints: writes go in pieces of at most 1 GiB.
constexpr std::size_t kMaxPieceBytes = std::size_t(1) << 30;
// Set to print what rank 0 received and spent, and the claims (bench/bench_mpi.py reads it).
constexpr const char* kStatsVariable = "GEOTRACE_MPI_STATS";

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// Adds the calling thread's processor time in its scope to `total`.
class CpuTimer {
 public:
  explicit CpuTimer(double& total) : total_(total), start_(thread_cpu_seconds()) {}
  ~CpuTimer() { total_ += thread_cpu_seconds() - start_; }
  CpuTimer(const CpuTimer&) = delete;
  CpuTimer& operator=(const CpuTimer&) = delete;

 private:
  double& total_;
  double start_;
};

// Sleeps between tests of a wait, longer and longer.
class Backoff {
 public:
  void pause() {
    if (++tests_ <= kTestsBeforeSleeping) return;
    std::this_thread::sleep_for(sleep_);
    sleep_ = std::min(kMaxSleep, sleep_ * 2);
  }

 private:
  int tests_ = 0;
  std::chrono::microseconds sleep_ = kFirstSleep;
};

// A chunk's buffers (BatchOutput::buffers): the points' (one text, or one per npy file), the
// summary's, then each path's Mark. Only the first two kinds are written: written() of them.
class Layout {
 public:
  explicit Layout(const ShardedOutput& o)
      : point_buffers_(!o.points ? 0 : o.format == OutputFormat::npy ? NpyFormatter::buffers() : 1) {}
  std::size_t point_buffers() const { return point_buffers_; }
  std::size_t summary() const { return point_buffers_; }
  std::size_t written() const { return point_buffers_ + 1; }
  std::size_t marks() const { return point_buffers_ + 1; }
  std::size_t count() const { return point_buffers_ + 2; }

 private:
  std::size_t point_buffers_;
};

// A path's points, and where its text ends in its chunk's first buffer (OBJ: its vertices, after
// which its polyline goes once numbered).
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

// A text output (--out as json, csv or obj; --summary; standard output): a temporary that every
// rank writes with MPI-IO, then renamed over the file as write_file_atomically does (links
// followed). Standard output, and a device or FIFO named as the output (/dev/stdout), cannot be
// renamed over: the temporary is then in the current folder and rank 0 copies it there.
struct TextTarget {
  std::string given;  // as the user gave it; empty: standard output
  fs::path temp, replaced;
  bool copied = false;

  TextTarget(const std::string& path, const char* role) : given(path) {
    const std::string pid = std::to_string(mpi::root_pid());
    copied = path.empty() || written_in_place(path);
    if (copied) {
      temp = fs::path(".geotrace-" + std::string(role) + ".tmp" + pid);
    } else {
      temp = temporary_path(path, mpi::root_pid());
      replaced = replaced_path(path);
    }
  }

  std::string name() const { return given.empty() ? std::string("standard output") : given; }

  // Rank 0, before the start: the temporary made, empty (a bad path fails here, as in one process).
  void make() const {
    if (!given.empty() && fs::is_directory(given)) throw InputError(given + ": is a directory");
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(name() + ": cannot write (" + std::string(std::strerror(errno)) + ")");
  }

  // Rank 0, once every rank has closed it.
  void commit() const {
    std::error_code ec;
    if (!copied) {
      fs::rename(temp, replaced, ec);
      if (ec) throw InputError(given + ": cannot write (" + ec.message() + ")");
      return;
    }
    std::ifstream in(temp, std::ios::binary);
    std::ofstream device;
    if (!given.empty()) device.open(given, std::ios::binary);
    std::ostream& out = given.empty() ? std::cout : device;
    out << in.rdbuf();
    out.flush();
    fs::remove(temp, ec);
    if (!out) throw InputError(name() + ": write failed");
  }
};

// One file every rank writes: opened and closed collectively.
class SharedFile {
 public:
  SharedFile(const fs::path& path, std::string name, std::uint64_t rows_at) : name_(std::move(name)), rows_at_(rows_at) {
    if (MPI_File_open(MPI_COMM_WORLD, path.c_str(), MPI_MODE_WRONLY | MPI_MODE_CREATE, MPI_INFO_NULL, &file_) !=
        MPI_SUCCESS)
      throw InputError(name_ + ": cannot write (MPI_File_open failed)");
  }
  ~SharedFile() {
    if (file_ != MPI_FILE_NULL) MPI_File_close(&file_);
  }
  SharedFile(const SharedFile&) = delete;
  SharedFile& operator=(const SharedFile&) = delete;

  std::uint64_t rows_at() const { return rows_at_; }

  void write_at(std::uint64_t offset, const std::string& bytes) {
    for (std::size_t at = 0; at < bytes.size(); at += kMaxPieceBytes) {
      const int n = int(std::min(kMaxPieceBytes, bytes.size() - at));
      MPI_Status status;
      int written = 0;
      if (MPI_File_write_at(file_, MPI_Offset(offset + at), bytes.data() + at, n, MPI_BYTE, &status) != MPI_SUCCESS ||
          MPI_Get_count(&status, MPI_BYTE, &written) != MPI_SUCCESS || written != n)
        throw InputError(name_ + ": write failed");
    }
  }

  void close() {
    if (MPI_File_close(&file_) != MPI_SUCCESS) throw InputError(name_ + ": write failed");
  }

 private:
  std::string name_;
  std::uint64_t rows_at_;
  MPI_File file_ = MPI_FILE_NULL;
};

// Every output of the run: on rank 0 the temporaries are made before the start (make), then every
// rank opens them (open); rank 0 completes and renames them at the end (finish).
class Outputs {
 public:
  Outputs(const ShardedOutput& o, const Layout& layout) : out_(o), layout_(layout) {
    if (o.points && o.format != OutputFormat::npy) points_.emplace(o.points_path, "out");
    if (o.summary) summary_.emplace(o.summary_path, "summary");
    for (const std::optional<TextTarget>* t : {&points_, &summary_})
      if (*t && (*t)->copied) mpi::remove_on_failure((*t)->temp);
  }

  // Rank 0: a run that stopped before committing (another rank's check failed, a bad path) leaves
  // no temporary (the npy folder's removes itself).
  ~Outputs() {
    std::error_code ec;
    if (!committed_)
      for (const TextTarget* t : made_) fs::remove(t->temp, ec);
  }
  Outputs(const Outputs&) = delete;
  Outputs& operator=(const Outputs&) = delete;

  // Rank 0, before the start: throws InputError when an output cannot be written.
  void make() {
    if (out_.points && out_.format == OutputFormat::npy) arrays_.emplace(out_.points_path, out_.info);
    for (std::optional<TextTarget>* t : {&points_, &summary_}) {
      if (!*t) continue;
      (*t)->make();
      made_.push_back(&**t);
    }
  }

  // Collective, after the start.
  void open() {
    files_.resize(layout_.written());
    if (points_) files_[0] = std::make_unique<SharedFile>(points_->temp, points_->name(), head().size());
    if (out_.points && out_.format == OutputFormat::npy) {
      const std::vector<NpyWriter::FileSlot> slots =
          NpyWriter::file_slots(temporary_path(out_.points_path, mpi::root_pid()), out_.info);
      for (std::size_t s = 0; s < slots.size(); ++s)
        if (!slots[s].path.empty())
          files_[s] = std::make_unique<SharedFile>(slots[s].path, out_.points_path, slots[s].rows_at);
    }
    if (summary_)
      files_[layout_.summary()] =
          std::make_unique<SharedFile>(summary_->temp, summary_->name(), SummaryFormatter::head().size());
    if (mpi::is_root()) {
      if (points_) files_[0]->write_at(0, head());
      if (summary_) files_[layout_.summary()]->write_at(0, SummaryFormatter::head());
    }
  }

  SharedFile* file(std::size_t buffer) const { return files_[buffer].get(); }

  // Collective, once every rank has written everything: `ends` are where each buffer's file ends,
  // `paths` and `points` the batch's. Only rank 0 writes the tails, the npy headers and meta.json
  // and renames the temporaries, once every rank has closed the files.
  void finish(const std::vector<std::uint64_t>& ends, std::size_t paths, std::size_t points) {
    if (mpi::is_root() && points_) files_[0]->write_at(ends[0], PathFormatter(out_.format, out_.info).tail());
    for (std::unique_ptr<SharedFile>& f : files_)
      if (f) f->close();
    MPI_Barrier(MPI_COMM_WORLD);  // every rank is done: only now may the outputs replace anything
    if (!mpi::is_root()) return;
    committed_ = true;  // from here on a failure is reported by fail_run, which removes what is left
    if (arrays_) arrays_->finish_written(paths, points);
    if (points_) points_->commit();
    if (summary_) summary_->commit();
  }

 private:
  std::string head() const { return PathFormatter(out_.format, out_.info).head(); }

  const ShardedOutput& out_;
  const Layout& layout_;
  std::optional<TextTarget> points_, summary_;
  std::optional<NpyWriter> arrays_;  // rank 0's: the folder, its headers and meta.json
  std::vector<const TextTarget*> made_;  // rank 0's temporaries
  bool committed_ = false;
  std::vector<std::unique_ptr<SharedFile>> files_;  // per written buffer; null where none
};

// The shared counter (the top of this file).
class Counter {
 public:
  struct Claim {
    std::uint64_t number, first;
  };

  Counter() {
    MPI_Win_allocate(mpi::is_root() ? MPI_Aint(sizeof(std::uint64_t)) : 0, int(sizeof(std::uint64_t)), MPI_INFO_NULL,
                     MPI_COMM_WORLD, &word_, &window_);
    MPI_Win_lock_all(MPI_MODE_NOCHECK, window_);
    if (mpi::is_root()) {
      *word_ = 0;
      MPI_Win_sync(window_);
    }
    MPI_Barrier(MPI_COMM_WORLD);
  }
  ~Counter() {
    MPI_Win_unlock_all(window_);
    MPI_Win_free(&window_);
  }
  Counter(const Counter&) = delete;
  Counter& operator=(const Counter&) = delete;

  Claim claim(std::uint64_t jobs) {
    const std::uint64_t add = (std::uint64_t(1) << kJobBits) + jobs;
    std::uint64_t old = 0;
    MPI_Fetch_and_op(&add, &old, MPI_UINT64_T, 0, 0, MPI_SUM, window_);
    MPI_Win_flush(0, window_);
    return {old >> kJobBits, old & kJobMask};
  }

 private:
  std::uint64_t* word_ = nullptr;
  MPI_Win window_ = MPI_WIN_NULL;
};

// What a rank spent and exchanged, for kStatsVariable (gathered on rank 0 at the end).
struct Stats {
  double claim_s = 0.0;         // processor time in claims (MPI_Fetch_and_op)
  double coordination_s = 0.0;  // in summing windows, testing them, placing claims (and writing)
  double write_s = 0.0;         // processor time in MPI_File_write_at of its own claims
  double waited_s = 0.0;        // wall time asleep waiting for other ranks
  double claims = 0.0, windows = 0.0, received_bytes = 0.0;
};

// One rank's share: the pipeline's hand-out (next) and write (add) stages, and the windows.
class Shard {
 public:
  Shard(std::size_t count, int threads, const Layout& layout, const ShardedOutput& out, Outputs& files)
      : count_(count), threads_(std::size_t(threads)), ranks_(std::size_t(mpi::size())),
        window_claims_(kClaimsPerRankPerWindow * ranks_), slot_words_(layout.written() + 3), layout_(layout),
        out_(out), obj_(out.points && out.format == OutputFormat::obj), files_(files), bases_(layout.written()),
        start_(std::chrono::steady_clock::now()) {
    for (std::size_t b = 0; b < bases_.size(); ++b)
      if (files_.file(b)) bases_[b] = files_.file(b)->rows_at();
    MPI_Comm_dup(MPI_COMM_WORLD, &counts_comm_);
    MPI_Comm_dup(MPI_COMM_WORLD, &texts_comm_);
  }
  ~Shard() {
    MPI_Comm_free(&counts_comm_);
    MPI_Comm_free(&texts_comm_);
  }
  Shard(const Shard&) = delete;
  Shard& operator=(const Shard&) = delete;

  // The pipeline's hand-out stage: the next chunk of the current claim, or of a new one; empty
  // once a claim finds no job left.
  JobRange next() {
    std::unique_lock lock(mutex_);
    if (claims_.empty() || claims_.back().handed == claims_.back().range.end) {
      if (finished_) return {};
      wait_for_room(lock);
      const std::uint64_t size = claim_size();
      Counter::Claim c;
      {
        const CpuTimer timer(stats_.claim_s);
        c = counter_.claim(size);
      }
      ++stats_.claims;
      last_claim_ = c.number;
      seen_jobs_ = std::min<std::uint64_t>(count_, c.first + size);
      if (c.first >= count_) {
        finished_ = true;
        post_ready_windows();
        return {};
      }
      Claim& claim = claims_.emplace_back();
      claim.number = c.number;
      claim.range = {std::size_t(c.first), std::size_t(std::min<std::uint64_t>(count_, c.first + size))};
      claim.handed = claim.range.first;
      claim.bytes = take_spare();
      post_ready_windows();  // claimed past a window: it may be ready
    }
    Claim& claim = claims_.back();
    const std::size_t size = claim.range.end - claim.range.first;
    const std::size_t chunk = std::clamp<std::size_t>(size / (threads_ * kChunksPerThread), 1, kChunkPaths);
    const JobRange range{claim.handed, std::min(claim.range.end, claim.handed + chunk)};
    claim.handed = range.end;
    return range;
  }

  // The pipeline's write stage: a chunk's bytes added to its claim's, in job order.
  void add(BatchChunk& chunk) {
    const std::lock_guard lock(mutex_);
    Claim* claim = nullptr;
    for (Claim& c : claims_)
      if (chunk.first >= c.range.first && chunk.first < c.range.end) claim = &c;
    if (!claim || chunk.first != claim->written_end())
      throw std::logic_error("mpi: chunk " + std::to_string(chunk.first) + " arrived out of order");
    const std::span<std::string> bytes = chunk.bytes;
    if (out_.points && out_.format == OutputFormat::npy)
      NpyFormatter::shift_offsets(bytes.first(layout_.point_buffers()), claim->points);
    const std::string& marks = bytes[layout_.marks()];
    const std::size_t text_before = out_.points ? claim->bytes[0].size() : 0;
    for (std::size_t at = 0; at + sizeof(Mark) <= marks.size(); at += sizeof(Mark)) {
      Mark m;
      std::memcpy(&m, marks.data() + at, sizeof m);
      m.text_end += text_before;
      claim->points += m.points;
      if (obj_) claim->marks.push_back(m);
    }
    for (std::size_t b = 0; b < layout_.written(); ++b) {
      claim->bytes[b] += bytes[b];
      bytes_ += bytes[b].size();
    }
    claim->written += chunk.jobs.size();
    paths_ += chunk.jobs.size();
    if (claim->complete()) post_ready_windows();
    // Tested now and then: MPI_Test moves the sums on (Open MPI progresses nonblocking
    // collectives inside MPI calls), but a test per chunk cost more than the sums themselves.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_test_ >= kTestInterval) {
      last_test_ = now;
      if (!pending_.empty()) {
        progress();
      } else {
        // Nothing to test: a call into MPI anyway, so that where the counter's atomics are done
        // in software (Open MPI's osc/pt2pt, networks without remote atomics) rank 0 serves the
        // others' claims while it traces.
        int flag = 0;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, counts_comm_, &flag, MPI_STATUS_IGNORE);
      }
    }
  }

  // After the pipeline: waits, sleeping, until every window of the batch is written.
  void finish() {
    std::unique_lock lock(mutex_);
    Backoff backoff;
    while (!(all_done_ && pending_.empty())) {
      post_ready_windows();
      progress();
      if (all_done_ && pending_.empty()) break;
      sleep(lock, backoff);
    }
  }

  const std::vector<std::uint64_t>& ends() const { return bases_; }
  std::uint64_t jobs() const { return jobs_written_; }
  std::uint64_t points() const { return points_before_; }
  const Stats& stats() const { return stats_; }

 private:
  struct Claim {
    std::uint64_t number = 0;  // in claim order
    JobRange range;
    std::size_t handed = 0;   // the end of the jobs handed to the pipeline
    std::size_t written = 0;  // jobs whose bytes are in `bytes`
    std::vector<std::string> bytes;  // per written buffer
    std::vector<Mark> marks;         // OBJ: per path
    std::uint64_t points = 0;
    std::size_t written_end() const { return range.first + written; }
    bool complete() const { return written_end() == range.end; }
  };

  struct Window {
    std::uint64_t index = 0;
    std::vector<std::uint64_t> sent, got;            // counts: per slot, then the ranks done
    std::vector<std::uint64_t> sent_texts, got_texts;  // OBJ: per slot, the numbered text's bytes
    MPI_Request request = MPI_REQUEST_NULL;
    bool texts = false;  // the second sum is posted
  };

  // Slot words: first job + 1 (0: an empty slot), jobs, bytes per written buffer, points.
  std::size_t slot(std::size_t s) const { return s * slot_words_; }
  std::size_t done_word() const { return window_claims_ * slot_words_; }
  std::uint64_t window_of(std::uint64_t claim) const { return claim / window_claims_; }

  std::uint64_t claim_size() const {
    const std::uint64_t left = count_ - std::min<std::uint64_t>(count_, seen_jobs_);
    std::uint64_t size = (left + kGuidedDivisor * ranks_ - 1) / (kGuidedDivisor * ranks_);
    if (paths_ == 0) {
      size = std::min<std::uint64_t>(size, kFirstClaimPathsPerThread * threads_);
    } else {
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      const double by_time = kClaimSeconds * double(paths_) / std::max(seconds, 1e-9);
      const double by_bytes = kClaimBytesPerThread * double(threads_) * double(paths_) / std::max(double(bytes_), 1.0);
      size = std::min<std::uint64_t>(size, std::uint64_t(std::min(by_time, by_bytes)));
    }
    return std::max<std::uint64_t>(size, 1);
  }

  // Before a new claim: while this rank is kWindowsAhead windows past the oldest window it has not
  // written and has posted that window (it waits for the others: if it had not, its own chunks
  // still in the pipeline would finish it, and with one thread they could not while it waits).
  void wait_for_room(std::unique_lock<std::mutex>& lock) {
    Backoff backoff;
    for (;;) {
      progress();
      if (pending_.empty() || window_of(last_claim_) < windows_written_ + kWindowsAhead) return;
      sleep(lock, backoff);
    }
  }

  void sleep(std::unique_lock<std::mutex>& lock, Backoff& backoff) {
    const auto t0 = std::chrono::steady_clock::now();
    lock.unlock();
    backoff.pause();
    lock.lock();
    stats_.waited_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  // Posts every window this rank can: one it has claimed past (or, done, the one of its last
  // claim), with its claims there complete; past its last claim's window, one at a time (the
  // previous summed) until a window finds every rank done.
  void post_ready_windows() {
    for (;;) {
      if (all_done_) return;
      const std::uint64_t w = windows_posted_;
      const bool passed = claims_made() && (window_of(last_claim_) > w || (finished_ && window_of(last_claim_) == w));
      const bool trailing = finished_ && window_of(last_claim_) < w && pending_.empty();
      if (!passed && !trailing) return;
      for (const Claim& c : claims_)
        if (window_of(c.number) == w && !c.complete()) return;
      post(w);
    }
  }

  bool claims_made() const { return stats_.claims > 0; }

  // Claims' buffers are reused, their capacity kept (as the pipeline's chunks'): fresh megabytes
  // per claim cost page faults (2 ranks writing the npy folder of bench_mpi.py's workload spent
  // 1.2 to 1.7 s of system time, 0.45 s with the buffers reused).
  std::vector<std::string> take_spare() {
    if (spare_.empty()) return std::vector<std::string>(layout_.written());
    std::vector<std::string> bytes = std::move(spare_.back());
    spare_.pop_back();
    return bytes;
  }
  void give_back(std::vector<std::string>&& bytes) {
    for (std::string& b : bytes) b.clear();
    spare_.push_back(std::move(bytes));
  }

  void post(std::uint64_t w) {
    const CpuTimer timer(stats_.coordination_s);
    Window& win = pending_.emplace_back();
    win.index = w;
    win.sent.assign(done_word() + 1, 0);
    win.got.assign(win.sent.size(), 0);
    for (const Claim& c : claims_) {
      if (window_of(c.number) != w) continue;
      std::uint64_t* s = &win.sent[slot(c.number - w * window_claims_)];
      s[0] = c.range.first + 1;
      s[1] = c.range.end - c.range.first;
      for (std::size_t b = 0; b < layout_.written(); ++b) s[2 + b] = c.bytes[b].size();
      s[2 + layout_.written()] = c.points;
    }
    win.sent[done_word()] = finished_ && window_of(last_claim_) <= w ? 1 : 0;
    MPI_Iallreduce(win.sent.data(), win.got.data(), int(win.sent.size()), MPI_UINT64_T, MPI_SUM, counts_comm_,
                   &win.request);
    ++windows_posted_;
  }

  // Completes what has been summed, oldest window first.
  void progress() {
    if (pending_.empty()) return;
    const CpuTimer timer(stats_.coordination_s);
    while (!pending_.empty()) {
      Window& win = pending_.front();
      int done = 0;
      MPI_Test(&win.request, &done, MPI_STATUS_IGNORE);
      if (!done) return;
      if (obj_ && !win.texts) {
        number_texts(win);
        continue;
      }
      write_window(win);
      pending_.pop_front();
    }
  }

  template <class Each>
  void for_each_claim(const Window& win, const Each& each) {
    std::uint64_t points = points_before_;
    for (std::size_t s = 0; s < window_claims_; ++s) {
      const std::uint64_t* rec = &win.got[slot(s)];
      if (rec[0] == 0) continue;
      Claim* mine = nullptr;
      for (Claim& c : claims_)
        if (c.number == win.index * window_claims_ + s) mine = &c;
      each(s, rec, mine, points);
      points += rec[2 + layout_.written()];
    }
  }

  // OBJ: this rank's claims of the window get their polylines, numbered after every earlier point;
  // the second sum gives every claim's text bytes.
  void number_texts(Window& win) {
    win.sent_texts.assign(window_claims_, 0);
    win.got_texts.assign(window_claims_, 0);
    for_each_claim(win, [&](std::size_t s, const std::uint64_t*, Claim* mine, std::uint64_t first_point) {
      if (!mine) return;
      std::string& text = numbered_;
      text.clear();
      std::uint64_t start = 0;
      for (const Mark& m : mine->marks) {
        text.append(mine->bytes[0], start, m.text_end - start);
        append_obj_polyline(text, first_point, m.points);
        start = m.text_end;
        first_point += m.points;
      }
      std::swap(mine->bytes[0], text);
      mine->marks = {};
      win.sent_texts[s] = mine->bytes[0].size();
    });
    MPI_Iallreduce(win.sent_texts.data(), win.got_texts.data(), int(window_claims_), MPI_UINT64_T, MPI_SUM,
                   texts_comm_, &win.request);
    win.texts = true;
  }

  // Every claim of the window placed; this rank's written at their offsets and dropped.
  void write_window(const Window& win) {
    stats_.received_bytes += double((win.got.size() + win.got_texts.size()) * sizeof(std::uint64_t));
    ++stats_.windows;
    for_each_claim(win, [&](std::size_t s, const std::uint64_t* rec, Claim* mine, std::uint64_t first_point) {
      if (rec[0] - 1 != jobs_written_) throw std::logic_error("mpi: the claims of a window are not consecutive");
      if (mine && out_.points && out_.format == OutputFormat::npy)
        NpyFormatter::shift_offsets(std::span(mine->bytes).first(layout_.point_buffers()), first_point);
      for (std::size_t b = 0; b < layout_.written(); ++b) {
        const std::uint64_t size = obj_ && b == 0 ? win.got_texts[s] : rec[2 + b];
        if (mine && files_.file(b) && size > 0) {
          const CpuTimer timer(stats_.write_s);
          files_.file(b)->write_at(bases_[b], mine->bytes[b]);
        }
        bases_[b] += size;
      }
      jobs_written_ += rec[1];
      points_before_ += rec[2 + layout_.written()];  // for_each_claim numbers from its value on entry
    });
    for (Claim& c : claims_)
      if (window_of(c.number) == win.index) give_back(std::move(c.bytes));
    std::erase_if(claims_, [&](const Claim& c) { return window_of(c.number) == win.index; });
    ++windows_written_;
    if (win.got[done_word()] == ranks_) all_done_ = true;
    if (out_.progress) out_.progress->update(jobs_written_);
  }

  std::size_t count_, threads_, ranks_, window_claims_, slot_words_;
  const Layout& layout_;
  const ShardedOutput& out_;
  bool obj_;
  Outputs& files_;
  Counter counter_;
  MPI_Comm counts_comm_ = MPI_COMM_NULL, texts_comm_ = MPI_COMM_NULL;
  std::mutex mutex_;  // the hand-out and write stages run at once, on different threads
  std::deque<Claim> claims_;  // this rank's, in claim order, until their window is written
  std::deque<Window> pending_;  // posted, not yet written, in window order
  std::vector<std::vector<std::string>> spare_;  // the buffers of written claims
  std::string numbered_;  // OBJ: a claim's text being numbered
  std::uint64_t last_claim_ = 0, seen_jobs_ = 0;
  bool finished_ = false;  // a claim found no job left
  bool all_done_ = false;  // a window found every rank finished
  std::uint64_t windows_posted_ = 0, windows_written_ = 0;
  // Where the next claim goes: per written buffer, its file's offset; the points and jobs before.
  std::vector<std::uint64_t> bases_;
  std::uint64_t points_before_ = 0, jobs_written_ = 0;
  // Measured on this rank, for claim_size.
  std::size_t paths_ = 0, bytes_ = 0;
  std::chrono::steady_clock::time_point start_, last_test_;
  Stats stats_;
};

// Rank 0 prints, for kStatsVariable, the claims and windows, what rank 0 received, and its own
// time beside the other ranks' (per rank: claims, coordination and write processor seconds,
// seconds asleep).
void print_stats(const Stats& mine, std::size_t paths) {
  constexpr int kFields = 7;
  // The writes made while placing a window are not coordination.
  const double coordination = mine.claim_s + mine.coordination_s - mine.write_s;
  const double row[kFields] = {mine.claims,  mine.windows, mine.received_bytes, coordination,
                               mine.claim_s, mine.write_s, mine.waited_s};
  std::vector<double> all(mpi::is_root() ? std::size_t(kFields * mpi::size()) : 0);
  MPI_Gather(row, kFields, MPI_DOUBLE, all.data(), kFields, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (!mpi::is_root() || !std::getenv(kStatsVariable)) return;
  double claims = 0.0;
  std::string per_rank;
  for (int r = 0; r < mpi::size(); ++r) {
    const double* f = &all[std::size_t(r * kFields)];
    claims += f[0];
    char text[160];
    std::snprintf(text, sizeof text, "%s%.0f/%.6f/%.6f/%.6f", r > 0 ? "," : "", f[0], f[3], f[5], f[6]);
    per_rank += text;
  }
  // Rank 0 received the windows' sums and the gather of these rows.
  const double received = mine.received_bytes + double(all.size() * sizeof(double));
  std::fprintf(stderr,
               "geotrace: mpi: ranks %d paths %zu claims %.0f windows %.0f bytes_to_rank0 %.0f rank0_coordination_s "
               "%.6f rank0_claim_s %.6f rank0_write_s %.6f per_rank claims/coordination_s/write_s/waited_s %s\n",
               mpi::size(), paths, claims, mine.windows, received, coordination, mine.claim_s, mine.write_s,
               per_rank.c_str());
}

// Calls `work`; an exception from it ends the job (fail_run) where it is thrown, before the stack
// unwinds past collectives that other ranks would wait in forever.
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
  if (count >= kMaxJobs)
    throw InputError("a batch of " + std::to_string(count) + " paths is more than mpirun shares (at most 2^35)");
  const Layout layout(output);
  Outputs outputs(output, layout);
  if (mpi::is_root()) outputs.make();  // a bad output path: an error before the start, as every check
  mpi::agree_to_start();
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  or_fail_run([&] {
    outputs.open();
    Shard shard(count, threads, layout, output, outputs);
    const ShardFormatter formatter(output);
    BatchOutput batch;
    batch.buffers = layout.count();
    batch.format = [&](const BatchPosition& at, const BatchJob& j, const GeodesicPath& path,
                       std::span<std::string> bytes) { formatter.format(at, j, path, bytes); };
    batch.write = [&](BatchChunk& chunk) { shard.add(chunk); };
    trace_batch_chunks(model, [&] { return shard.next(); }, job, options, batch);
    shard.finish();
    print_stats(shard.stats(), count);  // gathered always: a variable set on rank 0 alone must not hang
    outputs.finish(shard.ends(), shard.jobs(), shard.points());
  });
}

}  // namespace geotrace::cli
