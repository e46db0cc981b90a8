#include "new_directory.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "riderless/security/deployment.h"

namespace riderless::security {

void MakeDirectory(const std::string& path, mode_t mode) {
  if (::mkdir(path.c_str(), mode) != 0) {
    throw SecurityError(path + ": cannot create the directory (" + std::strerror(errno) + ")");
  }
  ::chmod(path.c_str(), mode);  // whatever the umask
}

// The deployment's own directory. Made here if it does not exist; if it does, only an empty
// directory (not a link) that this user owns and no one else may write to: in a shared
// folder such as /tmp another user could have made it first, and would read the CAs' keys.
void MakeDeploymentDirectory(const std::string& dir) {
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) throw SecurityError(dir + ": " + std::strerror(errno));
    MakeDirectory(dir, 0755);
    return;
  }
  const std::string refuse = dir + ": refused: ";
  if (S_ISLNK(st.st_mode)) throw SecurityError(refuse + "a symbolic link; give the directory itself");
  if (!S_ISDIR(st.st_mode)) throw SecurityError(refuse + "not a directory");
  if (st.st_uid != ::geteuid()) {
    throw SecurityError(refuse + "owned by another user (uid " + std::to_string(st.st_uid) +
                        "), who could read the keys made in it; choose a directory of your own");
  }
  if ((st.st_mode & (S_IWGRP | S_IWOTH)) != 0) {
    throw SecurityError(refuse + "writable by others (mode " +
                        std::to_string((st.st_mode >> 6) & 7) + std::to_string((st.st_mode >> 3) & 7) +
                        std::to_string(st.st_mode & 7) + "); chmod go-w it or choose another");
  }
  if (std::filesystem::exists(dir + "/identity_ca.pem") ||
      std::filesystem::exists(dir + "/permissions_ca.pem")) {
    throw SecurityError(dir + ": already holds a deployment (remove it, or choose another directory)");
  }
  if (!std::filesystem::is_empty(dir)) {
    throw SecurityError(refuse + "not empty; `init` makes a deployment only in a new or empty directory");
  }
}

std::string DeploymentWithIdentity(const std::string& directory, const std::string& identity) {
  std::error_code ec;
  const std::string dir = std::filesystem::canonical(directory, ec).string();
  if (ec) throw SecurityError(directory + ": no such directory");
  if (!std::filesystem::exists(dir + "/identity_ca.pem")) {
    throw SecurityError(dir + ": not a deployment (no identity_ca.pem; made by `riderless security init`?)");
  }
  if (identity.empty() || identity == "ca-keys" || identity.find('/') != std::string::npos ||
      identity.front() == '.') {
    throw SecurityError("'" + identity + "': not an identity name");
  }
  if (!std::filesystem::is_directory(dir + "/" + identity)) {
    throw SecurityError(dir + ": no identity '" + identity + "' in this directory");
  }
  return dir;
}

}  // namespace riderless::security
