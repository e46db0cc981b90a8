#include "riderless/plant/recorder.h"

#include "riderless/input/bounded_text.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

std::string RecordHeader(RecordLayout layout) {
  std::string header = layout.columns == RecordColumns::kWithLegs ? kRecordLegsHeader : kRecordHeader;
  if (layout.estimate) header += std::string(",") + kRecordEstimateColumns;
  return header;
}

Recorder::Recorder(const std::string& path, RecordColumns columns, std::size_t capacity,
                   std::chrono::milliseconds writer_interval)
    : Recorder(path, RecordLayout{columns, false}, capacity, writer_interval) {}

Recorder::Recorder(const std::string& path, RecordLayout layout, std::size_t capacity,
                   std::chrono::milliseconds writer_interval)
    : path_(path), layout_(layout), ring_(capacity), interval_(writer_interval) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error(path + ": cannot open the record file for writing (" +
                             std::strerror(errno) + ")");
  }
  const std::string header = RecordHeader(layout) + "\n";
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
    const bool legs = layout_.columns == RecordColumns::kWithLegs;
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
    if (layout_.estimate) {
      for (const double x : {r.phi_hat, r.delta_hat, r.phi_dot_hat, r.delta_dot_hat, r.v_hat,
                             r.gyro_bias, r.gyro_bias_hat}) {
        batch.push_back(',');
        AppendNumber(&batch, x);
      }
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

namespace {

// One cell of a record: "nan" or a number that uses the whole cell.
[[noreturn]] void BadRecord(const std::string& source, std::size_t line, const std::string& what) {
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
}

double RecordNumber(std::string_view cell, const std::string& source, std::size_t line) {
  if (cell == "nan") return NAN;
  const std::string c(cell);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(c.c_str(), &end);
  if (c.empty() || end != c.c_str() + c.size() || (errno == ERANGE && std::isinf(v))) {
    BadRecord(source, line, "'" + c.substr(0, 40) + "'; expected a number or nan");
  }
  return v;
}

std::int64_t RecordTime(std::string_view cell, const std::string& source, std::size_t line) {
  const std::string c(cell);
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(c.c_str(), &end, 10);
  // Plant clock times are ≥ 0 and far below 2^62 ns (146 years): differences cannot overflow.
  if (c.empty() || end != c.c_str() + c.size() || errno == ERANGE || v < 0 ||
      v > (std::int64_t{1} << 62)) {
    BadRecord(source, line, "period_start_ns '" + c.substr(0, 40) +
                                "'; expected an integer time in ns, 0 to 2^62");
  }
  return v;
}

}  // namespace

Record ReadRecordFile(const std::string& path) {
  std::string text;
  try {
    text = input::ReadBoundedFile(path, kMaxRecordBytes, "plant record file");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return ParseRecord(text, path);
}

Record ParseRecord(std::string_view text, const std::string& source) {
  std::vector<std::string_view> lines;
  try {
    lines = input::SplitBoundedLines(text, {kMaxRecordRows + 1, 1024}, source, "plant record");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  Record record;
  const std::string_view header = lines.empty() ? std::string_view() : lines[0];
  bool known = false;
  for (const RecordColumns columns : {RecordColumns::kStandard, RecordColumns::kWithLegs}) {
    for (const bool estimate : {false, true}) {
      if (header == RecordHeader({columns, estimate})) {
        record.columns = columns;
        record.estimate = estimate;
        known = true;
      }
    }
  }
  if (!known) {
    throw std::runtime_error(source + ": not a plant record (header '" +
                             std::string(header.substr(0, 80)) + "')");
  }
  const bool legs = record.columns == RecordColumns::kWithLegs;
  const std::size_t n_base = legs ? 16 : 10;
  const std::size_t n_cells = n_base + (record.estimate ? 7 : 0);
  std::vector<std::string_view> cells;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::size_t number = i + 1;
    const std::string_view line = lines[i];
    cells.clear();
    for (std::size_t b = 0;;) {
      const std::size_t e = line.find(',', b);
      cells.push_back(line.substr(b, e == std::string_view::npos ? e : e - b));
      if (e == std::string_view::npos) break;
      b = e + 1;
    }
    if (line.empty()) cells.clear();
    if (cells.size() != n_cells) {
      if (i + 1 == lines.size()) break;  // the last line, cut short
      BadRecord(source, number,
                std::to_string(cells.size()) + " fields; expected " + std::to_string(n_cells));
    }
    double v[14];
    for (std::size_t k = 0; k < 14; ++k) {
      v[k] = k < 10 || legs ? RecordNumber(cells[k], source, number) : NAN;
    }
    RecordRow r{v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12],
                v[13], 0,
                std::isnan(v[6]) ? CommandSample::Status::kMissing : CommandSample::Status::kFresh};
    if (legs) {
      r.period_start_ns = RecordTime(cells[14], source, number);
      const std::string_view c = cells[15];
      if (c == "fresh") {
        r.command = CommandSample::Status::kFresh;
      } else if (c == "late") {
        r.command = CommandSample::Status::kLate;
      } else if (c == "missing") {
        r.command = CommandSample::Status::kMissing;
      } else {
        BadRecord(source, number,
                  "command '" + std::string(c.substr(0, 40)) + "'; expected fresh, late or missing");
      }
    }
    if (record.estimate) {
      double* const estimate[] = {&r.phi_hat, &r.delta_hat, &r.phi_dot_hat, &r.delta_dot_hat,
                                  &r.v_hat,   &r.gyro_bias, &r.gyro_bias_hat};
      for (std::size_t k = 0; k < std::size(estimate); ++k) {
        *estimate[k] = RecordNumber(cells[n_base + k], source, number);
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
