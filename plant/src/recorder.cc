#include "riderless/plant/recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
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

Record ReadRecordFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the record file");
  Record record;
  std::string line;
  std::getline(in, line);
  if (line == kRecordLegsHeader) {
    record.columns = RecordColumns::kWithLegs;
  } else if (line != kRecordHeader) {
    throw std::runtime_error(path + ": not a plant record (header '" + line + "')");
  }
  const bool legs = record.columns == RecordColumns::kWithLegs;
  const std::size_t n_cells = legs ? 16 : 10;
  for (std::size_t number = 2; std::getline(in, line); ++number) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() != n_cells) {
      if (in.peek() == std::char_traits<char>::eof()) break;  // the last line, cut short
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " +
                               std::to_string(cells.size()) + " fields; expected " +
                               std::to_string(n_cells));
    }
    double v[14];
    for (std::size_t i = 0; i < 14; ++i) {
      v[i] = i < 10 || legs ? (cells[i] == "nan" ? NAN : std::stod(cells[i])) : NAN;
    }
    RecordRow r{v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12],
                v[13], 0,
                std::isnan(v[6]) ? CommandSample::Status::kMissing : CommandSample::Status::kFresh};
    if (legs) {
      r.period_start_ns = std::stoll(cells[14]);
      const std::string& c = cells[15];
      if (c == "fresh") {
        r.command = CommandSample::Status::kFresh;
      } else if (c == "late") {
        r.command = CommandSample::Status::kLate;
      } else if (c == "missing") {
        r.command = CommandSample::Status::kMissing;
      } else {
        throw std::runtime_error(path + ":" + std::to_string(number) + ": command '" + c +
                                 "'; expected fresh, late or missing");
      }
    }
    record.rows.push_back(r);
  }
  return record;
}

std::vector<RecordedMiss> MissedPeriods(const Record& record, std::int64_t period_ns) {
  if (record.columns != RecordColumns::kWithLegs) {
    throw std::invalid_argument("MissedPeriods: the record has no legs (--record-legs)");
  }
  std::vector<RecordedMiss> out;
  const auto& rows = record.rows;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0) {
      const std::int64_t step = rows[i].period_start_ns - rows[i - 1].period_start_ns;
      if (step > period_ns * 3 / 2) {
        out.push_back({rows[i - 1].period_start_ns, i - 1, true, step / period_ns - 1});
      }
    }
    if (rows[i].command != CommandSample::Status::kFresh) {
      out.push_back({rows[i].period_start_ns, i, false, 0});
    }
  }
  return out;
}

}  // namespace riderless::plant
