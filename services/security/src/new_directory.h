#pragma once

// Private to security/: the directories `init` and `bundle` write keys into.

#include <sys/types.h>

#include <string>

namespace riderless::security {

/// Makes `path` with `mode` (whatever the umask); one that exists already is refused
/// (SecurityError): its maker could read what is written into it.
void MakeDirectory(const std::string& path, mode_t mode);

/// Makes `dir` (0755) if it does not exist; if it does, accepts only an empty directory (not
/// a link) that this user owns and no one else may write to. Otherwise throws SecurityError
/// saying which: in a shared folder such as /tmp another user could have made it first.
void MakeDeploymentDirectory(const std::string& dir);

/// The canonical path of `directory`, an existing deployment (it has identity_ca.pem), and
/// checks that `identity` is one of its identities (a plain folder name, not ca-keys);
/// throws SecurityError saying which is wrong. For bundle and revoke.
std::string DeploymentWithIdentity(const std::string& directory, const std::string& identity);

}  // namespace riderless::security
