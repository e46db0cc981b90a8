#include "riderless/plant/recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <stdexcept>

namespace riderless::plant {
namespace {

// Writes all of `data` (retrying short writes). False with errno set on failure.
bool WriteAll(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void AppendNumber(std::string* out, double x) {
  char buf[32];
  int n;
  if (std::isnan(x)) {
    n = std::snprintf(buf, sizeof buf, "nan");
  } else {
    n = std::snprintf(buf, sizeof buf, "%.9g", x);
  }
  out->append(buf, static_cast<std::size_t>(n));
}

}  // namespace

Recorder::Recorder(const std::string& path, RecordColumns columns, std::size_t capacity,
                   std::chrono::milliseconds writer_interval)
    : path_(path), columns_(columns), ring_(capacity), interval_(writer_interval) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error(path + ": cannot open the record file for writing (" +
                             std::strerror(errno) + ")");
  }
  const std::string header =
      std::string(columns == RecordColumns::kWithLegs ? kRecordLegsHeader : kRecordHeader) + "\n";
  if (!WriteAll(fd_, header.data(), header.size())) {
    const std::string why = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error(path + ": cannot write the record header (" + why + ")");
  }
  writer_ = std::thread([this] { WriterLoop(); });
}

Recorder::~Recorder() {
  try {
    Stop();
  } catch (...) {
    // A destructor must not throw; Stop() reports the error to callers that ask.
  }
}

bool Recorder::Record(const RecordRow& row) noexcept {
  if (ring_.TryPush(row)) return true;
  dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool Recorder::Drain() {
  std::string batch;
  batch.reserve(4096);
  RecordRow r;
  std::uint64_t n = 0;
  while (ring_.TryPop(&r)) {
    const double fields[] = {r.t,          r.phi,          r.delta,         r.phi_dot,
                             r.delta_dot,  r.v,            r.u_cmd,         r.u_applied,
                             r.t_phi,      r.latency_us,   r.state_out_us,  r.to_controller_us,
                             r.compute_us, r.to_plant_us};
    const bool legs = columns_ == RecordColumns::kWithLegs;
    const std::size_t n_fields = legs ? std::size(fields) : 10;
    for (std::size_t i = 0; i < n_fields; ++i) {
      if (i) batch.push_back(',');
      AppendNumber(&batch, fields[i]);
    }
    if (legs) {
      // An integer: a double's 9 significant digits would lose the nanoseconds.
      char stamp[24];
      const int n_stamp =
          std::snprintf(stamp, sizeof stamp, ",%lld", static_cast<long long>(r.period_start_ns));
      batch.append(stamp, static_cast<std::size_t>(n_stamp));
      batch += r.command == CommandSample::Status::kFresh  ? ",fresh"
               : r.command == CommandSample::Status::kLate ? ",late"
                                                           : ",missing";
    }
    batch.push_back('\n');
    ++n;
  }
  if (batch.empty()) return true;
  // Whole lines only, in one write per batch: a killed process leaves complete rows (the
  // kernel has them once write() returns; no user-space buffer to lose).
  if (!WriteAll(fd_, batch.data(), batch.size())) return false;
  written_.fetch_add(n, std::memory_order_relaxed);
  return true;
}

void Recorder::WriterLoop() {
  while (!stop_.load(std::memory_order_acquire)) {
    if (!failed_.load() && !Drain()) {
      error_ = std::strerror(errno);
      failed_.store(true);
    }
    std::this_thread::sleep_for(interval_);
  }
}

void Recorder::Stop() {
  if (stopped_) return;
  stopped_ = true;
  stop_.store(true, std::memory_order_release);
  if (writer_.joinable()) writer_.join();
  if (!failed_.load() && !Drain()) {
    error_ = std::strerror(errno);
    failed_.store(true);
  }
  ::close(fd_);
  fd_ = -1;
  if (failed_.load()) throw std::runtime_error(path_ + ": writing the record failed (" + error_ + ")");
}

}  // namespace riderless::plant
