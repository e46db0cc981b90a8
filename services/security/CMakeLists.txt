# DDS Security deployments: keys, certificates, signed governance and permissions (OpenSSL),
# and the start-up checks every process runs before it hands the files to its vendor. No
# vendor header: bus/ turns the checked files into each vendor's properties.

riderless_library(riderless_security
  SOURCES src/pki.cc src/documents.cc src/deployment.cc src/init.cc src/new_directory.cc src/bundle.cc src/revocation.cc src/revoke.cc
  PRIVATE_DEPS OpenSSL::Crypto)

riderless_test(security_deployment_test SOURCES src/deployment_test.cc DEPS riderless_security)
