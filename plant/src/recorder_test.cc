#include "riderless/plant/recorder.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("riderless-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

// Parses a record file: the header, then rows of 10 numbers (15 with the legs). Fails the
// test on a malformed line.
std::vector<std::vector<double>> ReadCsv(const std::string& path,
                                         RecordColumns columns = RecordColumns::kStandard) {
  const bool legs = columns == RecordColumns::kWithLegs;
  std::ifstream in(path);
  std::string line;
  EXPECT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, legs ? kRecordLegsHeader : kRecordHeader);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string f;
    // The command column (with the legs) as a number: fresh 0, late 1, missing 2.
    while (std::getline(fields, f, ',')) {
      row.push_back(f == "nan"       ? std::nan("")
                    : f == "fresh"   ? 0.0
                    : f == "late"    ? 1.0
                    : f == "missing" ? 2.0
                                     : std::stod(f));
    }
    EXPECT_EQ(row.size(), legs ? 16u : 10u) << "line: " << line;
    rows.push_back(row);
  }
  return rows;
}

RecordRow Row(int k) {
  const double t = k * 0.01;
  return {t, 0.1 * k, -0.2, 0.3, 0.4, 1.7, k % 7 == 0 ? std::nan("") : 0.5, 0.5, -26.0, 12.5,
          3.0, 150.0, 0.25, k % 7 == 0 ? std::nan("") : 90.0, 1'234'567'890'123'456'789 + k,
          k % 7 == 0 ? CommandSample::Status::kMissing
          : k == 9   ? CommandSample::Status::kLate
                     : CommandSample::Status::kFresh};
}

TEST(RecorderTest, FileIsParseableAfterTheWriterStops) {
  const std::string path = TempPath("rec.csv");
  {
    Recorder rec(path);
    for (int k = 0; k < 1050; ++k) {
      ASSERT_TRUE(rec.Record(Row(k)));
      if (k % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    rec.Stop();
    EXPECT_EQ(rec.written(), 1050u);
    EXPECT_EQ(rec.dropped(), 0u);
  }
  const auto rows = ReadCsv(path);
  ASSERT_EQ(rows.size(), 1050u);
  EXPECT_DOUBLE_EQ(rows[3][0], 0.03);
  EXPECT_DOUBLE_EQ(rows[3][1], 0.3);
  EXPECT_TRUE(std::isnan(rows[7][6]));
  EXPECT_DOUBLE_EQ(rows[8][8], -26.0);
  EXPECT_DOUBLE_EQ(rows[8][9], 12.5);
  std::filesystem::remove(path);
}

TEST(RecorderTest, WithLegsTheLatencysLegsAndThePeriodStartFollow) {
  const std::string path = TempPath("legs.csv");
  {
    Recorder rec(path, RecordColumns::kWithLegs);
    for (int k = 0; k < 20; ++k) ASSERT_TRUE(rec.Record(Row(k)));
    rec.Stop();
  }
  const auto rows = ReadCsv(path, RecordColumns::kWithLegs);
  ASSERT_EQ(rows.size(), 20u);
  EXPECT_DOUBLE_EQ(rows[8][9], 12.5);
  EXPECT_DOUBLE_EQ(rows[8][10], 3.0);
  EXPECT_DOUBLE_EQ(rows[8][11], 150.0);
  EXPECT_DOUBLE_EQ(rows[8][12], 0.25);
  EXPECT_DOUBLE_EQ(rows[8][13], 90.0);
  EXPECT_TRUE(std::isnan(rows[7][13]));
  EXPECT_EQ(rows[7][15], 2.0);  // missing
  EXPECT_EQ(rows[9][15], 1.0);  // late
  {
    // The period's start to the nanosecond (a double would round it).
    std::ifstream in(path);
    std::string line;
    for (int i = 0; i <= 9; ++i) std::getline(in, line);
    EXPECT_TRUE(line.ends_with(",1234567890123456797,fresh")) << line;
  }
  std::filesystem::remove(path);
}

TEST(RecordReaderTest, ReadsBackWhatTheRecorderWrote) {
  for (const RecordColumns columns : {RecordColumns::kStandard, RecordColumns::kWithLegs}) {
    const std::string path = TempPath("readback.csv");
    {
      Recorder rec(path, columns);
      for (int k = 0; k < 20; ++k) ASSERT_TRUE(rec.Record(Row(k)));
      rec.Stop();
    }
    const Record r = ReadRecordFile(path);
    EXPECT_EQ(r.columns, columns);
    ASSERT_EQ(r.rows.size(), 20u);
    EXPECT_DOUBLE_EQ(r.rows[8].t_phi, -26.0);
    EXPECT_TRUE(std::isnan(r.rows[7].u_cmd));
    EXPECT_EQ(r.rows[7].command, CommandSample::Status::kMissing);
    if (columns == RecordColumns::kWithLegs) {
      EXPECT_DOUBLE_EQ(r.rows[8].to_controller_us, 150.0);
      EXPECT_EQ(r.rows[9].period_start_ns, 1'234'567'890'123'456'798);
      EXPECT_EQ(r.rows[9].command, CommandSample::Status::kLate);
    } else {
      EXPECT_TRUE(std::isnan(r.rows[8].to_controller_us));
      EXPECT_EQ(r.rows[9].command, CommandSample::Status::kFresh);  // cannot tell late
    }
    std::filesystem::remove(path);
  }
}

// The estimate's seven columns close the row, after the legs if they are there too; read back
// they fill the row's estimate fields (NaN kept), and without them those fields are NaN.
TEST(RecorderTest, WithTheEstimateSevenColumnsCloseTheRowAndReadBack) {
  for (const RecordColumns columns : {RecordColumns::kStandard, RecordColumns::kWithLegs}) {
    const std::string path = TempPath("estimate.csv");
    {
      Recorder rec(path, RecordLayout{columns, true});
      for (int k = 0; k < 5; ++k) {
        RecordRow row = Row(k);
        row.phi_hat = 0.1 * k + 0.003;
        row.delta_hat = -0.19;
        row.phi_dot_hat = 0.31;
        row.delta_dot_hat = 0.41;
        row.v_hat = 1.87;
        row.gyro_bias = 8.7e-4;
        row.gyro_bias_hat = k == 2 ? std::nan("") : 8.5e-4;
        ASSERT_TRUE(rec.Record(row));
      }
      rec.Stop();
    }
    {
      std::ifstream in(path);
      std::string header, line;
      std::getline(in, header);
      EXPECT_EQ(header, (columns == RecordColumns::kWithLegs ? std::string(kRecordLegsHeader)
                                                             : std::string(kRecordHeader)) +
                            ",phi_hat,delta_hat,phi_dot_hat,delta_dot_hat,v_hat,gyro_bias,gyro_bias_hat");
      for (int i = 0; i < 3; ++i) std::getline(in, line);
      EXPECT_TRUE(line.ends_with(",0.203,-0.19,0.31,0.41,1.87,0.00087,nan")) << line;
    }
    const Record r = ReadRecordFile(path);
    EXPECT_TRUE(r.estimate);
    EXPECT_EQ(r.columns, columns);
    ASSERT_EQ(r.rows.size(), 5u);
    EXPECT_DOUBLE_EQ(r.rows[3].phi, 0.3);
    EXPECT_DOUBLE_EQ(r.rows[3].phi_hat, 0.303);
    EXPECT_DOUBLE_EQ(r.rows[3].v_hat, 1.87);
    EXPECT_DOUBLE_EQ(r.rows[3].gyro_bias, 8.7e-4);
    EXPECT_DOUBLE_EQ(r.rows[3].gyro_bias_hat, 8.5e-4);
    EXPECT_TRUE(std::isnan(r.rows[2].gyro_bias_hat));
    EXPECT_DOUBLE_EQ(r.rows[3].t_phi, -26.0);
    if (columns == RecordColumns::kWithLegs) {
      EXPECT_EQ(r.rows[3].period_start_ns, 1'234'567'890'123'456'792);
    }
    std::filesystem::remove(path);
  }
  // Without the estimate: the header as ever, and the fields NaN when read back.
  const std::string path = TempPath("no-estimate.csv");
  {
    Recorder rec(path, RecordLayout{RecordColumns::kStandard, false});
    RecordRow row = Row(1);
    row.phi_hat = 1.0;
    ASSERT_TRUE(rec.Record(row));
    rec.Stop();
  }
  ASSERT_EQ(ReadCsv(path).size(), 1u);  // the ten columns and their header, exactly
  const Record r = ReadRecordFile(path);
  EXPECT_FALSE(r.estimate);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_TRUE(std::isnan(r.rows[0].phi_hat));
  std::filesystem::remove(path);
}

TEST(RecordReaderTest, AnEstimateRowShortOfAColumnIsRefused) {
  const std::string path = TempPath("bad-estimate.csv");
  {
    std::ofstream out(path);
    out << RecordHeader({RecordColumns::kStandard, true}) << "\n0,0,0,0,0,1,0,0,0,1,0,0,0,0,1,0\n"
        << "0.01,0,0,0,0,1,0,0,0,1,0,0,0,0,1,0,0\n0.02,0,0,0,0,1,0,0,0,1,0,0,0,0,1,0,0\n";
  }
  try {
    ReadRecordFile(path);
    ADD_FAILURE() << "accepted a row of 16 fields under a 17-column header";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":2: 16 fields; expected 17"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(RecordReaderTest, ABadFileIsNamedWithItsLine) {
  const std::string path = TempPath("bad.csv");
  {
    std::ofstream out(path);
    out << kRecordLegsHeader << "\n0,0,0,0,0,1,0,0,0,1,1,1,1,1,10,fresh\n"
        << "0.01,0,0,0,0,1,0,0,0,1,1,1,1,1,20,maybe\n0.02,0,0,0,0,1,0,0,0,1,1,1,1,1,30,fresh\n";
  }
  try {
    ReadRecordFile(path);
    ADD_FAILURE() << "accepted a bad command cell";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("maybe"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << "a,b,c\n";
  }
  EXPECT_THROW(ReadRecordFile(path), std::runtime_error);
  std::filesystem::remove(path);
}

TEST(RecordReaderTest, MissedPeriodsAreLateMissingAndSkippedOnes) {
  constexpr std::int64_t kP = 10'000'000;
  Record r;
  r.columns = RecordColumns::kWithLegs;
  auto row = [](std::int64_t start, CommandSample::Status s) {
    RecordRow x{};
    x.period_start_ns = start;
    x.command = s;
    return x;
  };
  using S = CommandSample::Status;
  r.rows = {row(0, S::kFresh), row(kP, S::kLate), row(2 * kP, S::kMissing),
            row(5 * kP, S::kFresh),  // periods 3 and 4 skipped: period 2 overran
            row(6 * kP, S::kFresh)};
  const auto m = MissedPeriods(r, kP);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].start_ns, kP);
  EXPECT_FALSE(m[0].skipped);
  EXPECT_EQ(m[1].start_ns, 2 * kP);
  EXPECT_FALSE(m[1].skipped);
  EXPECT_EQ(m[2].start_ns, 2 * kP);  // judged by the period that overran
  EXPECT_TRUE(m[2].skipped);
  EXPECT_EQ(m[2].periods_skipped, 2);
  EXPECT_EQ(m[2].row, 2u);
  r.columns = RecordColumns::kStandard;
  EXPECT_THROW(MissedPeriods(r, kP), std::invalid_argument);
}

TEST(RecorderTest, FullRingDropsAndCounts) {
  const std::string path = TempPath("drop.csv");
  Recorder rec(path, RecordColumns::kStandard, /*capacity=*/8, std::chrono::milliseconds(10000));
  int accepted = 0;
  for (int k = 0; k < 20; ++k) accepted += rec.Record(Row(k)) ? 1 : 0;
  EXPECT_EQ(accepted, 8);
  EXPECT_EQ(rec.dropped(), 12u);
  // Stop() still writes what was queued, without waiting for the interval.
  const auto start = std::chrono::steady_clock::now();
  rec.Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(11));
  EXPECT_EQ(ReadCsv(path).size(), 8u);
  std::filesystem::remove(path);
}

TEST(RecorderTest, KilledRunLeavesAReadableFile) {
  const std::string path = TempPath("killed.csv");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    Recorder rec(path, RecordColumns::kStandard, 8192, std::chrono::milliseconds(5));
    for (int k = 0;; ++k) {
      rec.Record(Row(k));
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  const auto rows = ReadCsv(path);  // header and whole rows only
  EXPECT_GT(rows.size(), 50u);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_NEAR(rows[i][0], 0.01 * i, 1e-9);
  std::filesystem::remove(path);
}

TEST(RecorderTest, UnwritablePathNamesIt) {
  try {
    Recorder rec("/nonexistent-dir/x.csv");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace riderless::plant
