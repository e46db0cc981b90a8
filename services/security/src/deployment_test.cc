#include "riderless/security/deployment.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace riderless::security {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

// A path of this test's own under the temporary directory, nothing there yet.
std::string FreshPath(const std::string& prefix) {
  const std::string path =
      (fs::temp_directory_path() / (prefix + std::to_string(::getpid()) + "-" +
                                    ::testing::UnitTest::GetInstance()->current_test_info()->name()))
          .string();
  fs::remove_all(path);
  return path;
}

class Deployment : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = FreshPath("rl-sec-");
    InitOptions o;
    o.directory = dir_;
    o.bicycle_id = 7;
    o.roles = {{"plant", {{"riderless/state"}, {"riderless/command"}, {}}, 0},
               {"monitor", {{"riderless/health"}, {"riderless/state", "riderless/command"}, {}}, 0}};
    InitDirectory(o);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The message CheckIdentity throws, or "" when it passes.
  std::string Fault(std::string_view identity, std::string_view vendor, CheckOptions o = {}) {
    try {
      CheckIdentity(dir_, identity, vendor, o);
      return "";
    } catch (const SecurityError& e) {
      return e.what();
    }
  }

  std::string dir_;
};

TEST_F(Deployment, EveryIdentityPassesForBothVendors) {
  for (auto vendor : {kCycloneDds, kFastDds}) {
    EXPECT_EQ(Fault("plant", vendor), "");
    EXPECT_EQ(Fault("monitor", vendor), "");
  }
  const auto f = CheckIdentity(dir_, "plant", kFastDds);
  EXPECT_EQ(f.certificate, fs::canonical(dir_).string() + "/plant/fastdds/cert.pem");
  EXPECT_EQ(fs::status(f.private_key).permissions() & fs::perms::group_all, fs::perms::none);
  EXPECT_EQ(fs::status(dir_ + "/ca-keys").permissions() & fs::perms::others_all, fs::perms::none);
}

TEST_F(Deployment, SubjectsNameRoleBicycleAndVendorAndSortCycloneFirst) {
  const auto reports = DescribeDirectory(dir_);
  ASSERT_EQ(reports.size(), 4u);
  for (const auto& r : reports) {
    EXPECT_EQ(r.fault, "") << r.identity << "/" << r.vendor;
    EXPECT_EQ(r.subject.rfind("CN=" + r.identity + ".bicycle7." + r.vendor, 0), 0u) << r.subject;
    EXPECT_NE(r.subject.find(",O=riderless"), std::string::npos) << r.subject;
  }
  EXPECT_EQ(reports[0].identity, "monitor");
  EXPECT_EQ(reports[0].grant.publish, std::vector<std::string>{"riderless/health"});
  EXPECT_EQ(reports[2].identity, "plant");
  EXPECT_EQ(reports[2].grant.subscribe, std::vector<std::string>{"riderless/command"});
}

TEST_F(Deployment, TamperedPermissionsAreRefusedNamingTheFile) {
  const std::string p = dir_ + "/plant/cyclonedds/permissions.p7s";
  std::string doc = Read(p);
  const auto at = doc.find("<topic>riderless/state</topic>");
  ASSERT_NE(at, std::string::npos);
  doc.replace(at, 30, "<topic>riderless/gains</topic>");  // grant itself the gains
  Write(p, doc);
  const auto fault = Fault("plant", kCycloneDds);
  EXPECT_NE(fault.find(fs::canonical(p).string() + ": signature does not verify"), std::string::npos) << fault;
  EXPECT_EQ(Fault("plant", kFastDds), "");  // the other vendor's files are untouched
}

TEST_F(Deployment, TamperedGovernanceIsRefused) {
  const std::string g = dir_ + "/governance.p7s";
  std::string doc = Read(g);
  const auto at = doc.find("<allow_unauthenticated_participants>false");
  ASSERT_NE(at, std::string::npos);
  doc.replace(at, 41, "<allow_unauthenticated_participants>true ");
  Write(g, doc);
  EXPECT_NE(Fault("monitor", kFastDds).find("governance.p7s: signature does not verify"), std::string::npos);
}

TEST_F(Deployment, ExpiredAndNotYetValidCertificatesAreRefused) {
  CheckOptions later;
  later.now = std::time(nullptr) + 400L * 86400;
  EXPECT_NE(Fault("plant", kFastDds, later).find("certificate expired on"), std::string::npos);
  CheckOptions earlier;
  earlier.now = std::time(nullptr) - 2L * 86400;
  EXPECT_NE(Fault("plant", kFastDds, earlier).find("not valid before"), std::string::npos);
}

// Fast DDS 2.9 reads the permissions' validity as local time (documents.h, kZoneSlack): a
// directory made now is valid now in every zone from UTC-12 to UTC+14, for both vendors.
TEST_F(Deployment, AFreshDirectoryIsValidAtOnceInEveryTimeZone) {
  const char* saved = std::getenv("TZ");
  const std::string restore = saved ? saved : "";
  for (const char* tz : {"XST12", "XST8", "UTC0", "JST-9", "LINT-14"}) {
    ::setenv("TZ", tz, 1);
    ::tzset();
    for (auto vendor : {kCycloneDds, kFastDds}) {
      EXPECT_EQ(Fault("plant", vendor), "") << "TZ=" << tz << " " << vendor;
    }
  }
  if (saved) {
    ::setenv("TZ", restore.c_str(), 1);
  } else {
    ::unsetenv("TZ");
  }
  ::tzset();
}

TEST_F(Deployment, FilesOfTwoIdentitiesMixedAreRefused) {
  fs::copy_file(dir_ + "/monitor/fastdds/permissions.p7s", dir_ + "/plant/fastdds/permissions.p7s",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(Fault("plant", kFastDds).find("files of two identities mixed"), std::string::npos);
  fs::copy_file(dir_ + "/monitor/cyclonedds/key.pem", dir_ + "/plant/cyclonedds/key.pem",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(Fault("plant", kCycloneDds).find("key.pem: not the key of"), std::string::npos);
}

TEST_F(Deployment, ACertificateOfTheOtherVendorsTierIsRefused) {
  // Fast DDS would use the Cyclone DDS certificate: its subject sorts first, so Fast DDS
  // would start handshakes with Cyclone DDS peers, which fail.
  fs::rename(dir_ + "/plant/fastdds", dir_ + "/plant/saved");
  fs::rename(dir_ + "/plant/cyclonedds", dir_ + "/plant/fastdds");
  const auto fault = Fault("plant", kFastDds);
  EXPECT_NE(fault.find("handshake order"), std::string::npos) << fault;
  CheckOptions measuring;
  measuring.allow_any_handshake_tier = true;
  EXPECT_EQ(Fault("plant", kFastDds, measuring), "");
}

TEST_F(Deployment, MissingFilesUnknownIdentitiesAndOtherDomainsAreRefused) {
  fs::remove(dir_ + "/plant/fastdds/cert.pem");
  EXPECT_NE(Fault("plant", kFastDds).find("cert.pem: missing or unreadable"), std::string::npos);
  EXPECT_NE(Fault("operator", kFastDds).find("no identity 'operator' in this directory (it has: monitor, plant)"),
            std::string::npos);
  CheckOptions far;
  far.domain_id = 240;
  EXPECT_NE(Fault("monitor", kFastDds, far).find("no domain rule for domain 240"), std::string::npos);
  EXPECT_THROW(DescribeDirectory(dir_ + "/nowhere"), SecurityError);
  InitOptions again;
  again.directory = dir_;
  EXPECT_THROW(InitDirectory(again), SecurityError);  // never overwrites a deployment
}

// Issue 27: revocation. The revoked identity fails its start-up check for both vendors, the
// others pass; a list changed after signing stops every identity (it cannot be trusted).
TEST_F(Deployment, ARevokedIdentityIsRefusedAndATamperedListStopsAll) {
  const auto added = RevokeIdentity(dir_, "monitor");
  EXPECT_EQ(added.size(), 2u);
  EXPECT_TRUE(RevokeIdentity(dir_, "monitor").empty());  // already on the list
  for (auto vendor : {kCycloneDds, kFastDds}) {
    EXPECT_NE(Fault("monitor", vendor).find("cert.pem: revoked (serial"), std::string::npos);
    EXPECT_EQ(Fault("plant", vendor), "");
  }
  EXPECT_THROW(RevokeIdentity(dir_, "nobody"), SecurityError);
  const std::string list = dir_ + "/identity_crl.pem";
  std::string pem = Read(list);
  pem[pem.size() / 2] = pem[pem.size() / 2] == 'A' ? 'B' : 'A';
  Write(list, pem);
  EXPECT_NE(Fault("plant", kFastDds).find("identity_crl.pem: "), std::string::npos);
  Write(list, std::string((1 << 20) + 1, 'A'));  // a file no deployment writes
  EXPECT_NE(Fault("plant", kFastDds).find("identity_crl.pem: over 1048576 bytes"), std::string::npos);
  Write(list, "\x01\xff garbage");
  EXPECT_NE(Fault("plant", kCycloneDds).find("not a PEM X.509 revocation list"), std::string::npos);
}

// Issue 27: `init` in a shared folder. Another user who makes the directory first (or a link
// in its place, or leaves it writable to all) would read the CAs' keys made in it.
class InitDirectoryChecks : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = FreshPath("rl-init-");
    fs::create_directories(base_);
  }
  void TearDown() override { fs::remove_all(base_); }
  std::string Refusal(const std::string& dir) {
    InitOptions o;
    o.directory = dir;
    o.roles = {{"plant", {{"riderless/state"}, {"riderless/command"}, {}}, 0}};
    try {
      InitDirectory(o);
      return "";
    } catch (const SecurityError& e) {
      return e.what();
    }
  }
  std::string base_;
};

TEST_F(InitDirectoryChecks, AnEmptyDirectoryOfOneselfIsUsedAndKeysAreMadeOnlyForTheOwner) {
  const std::string dir = base_ + "/mine";
  fs::create_directory(dir);
  fs::permissions(dir, fs::perms::owner_all);
  EXPECT_EQ(Refusal(dir), "");
  EXPECT_EQ(fs::status(dir + "/plant/fastdds/key.pem").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(fs::status(dir + "/ca-keys").permissions() & fs::perms::all, fs::perms::owner_all);
  EXPECT_EQ(Refusal(base_ + "/new"), "");  // made here
}

TEST_F(InitDirectoryChecks, ALinkAWritableOrAFullDirectoryIsRefused) {
  fs::create_directory(base_ + "/target");
  fs::create_directory_symlink(base_ + "/target", base_ + "/link");
  EXPECT_NE(Refusal(base_ + "/link").find("a symbolic link"), std::string::npos);
  fs::create_directory(base_ + "/open");
  fs::permissions(base_ + "/open", fs::perms::all);
  EXPECT_NE(Refusal(base_ + "/open").find("writable by others (mode 777)"), std::string::npos);
  fs::create_directory(base_ + "/full");
  Write(base_ + "/full/notes.txt", "x");
  EXPECT_NE(Refusal(base_ + "/full").find("not empty"), std::string::npos);
  EXPECT_TRUE(fs::is_empty(base_ + "/target"));
  EXPECT_TRUE(fs::is_empty(base_ + "/open"));
}

TEST_F(InitDirectoryChecks, ADirectoryOfAnotherUserIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to give a directory to another user";
  const std::string dir = base_ + "/theirs";
  fs::create_directory(dir);
  ASSERT_EQ(::chown(dir.c_str(), 12345, 12345), 0);
  EXPECT_NE(Refusal(dir).find("owned by another user (uid 12345)"), std::string::npos);
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace riderless::security
