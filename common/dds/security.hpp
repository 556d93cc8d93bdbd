#pragma once
/// @file
/// DDS Security (OMG DDS Security 1.1 builtin plugins: PKI-DH authentication,
/// Access-Permissions access control, AES-GCM-GMAC encryption) for a participant's QoS,
/// from the `dds:` config.
///
/// Security material follows the layout of `deploy/security/make-pki.sh`:
///   DIR/ca/identity_ca.cert.pem, DIR/ca/permissions_ca.cert.pem, DIR/governance.p7s,
///   DIR/identities/NAME/{cert.pem,key.pem,permissions.p7s}
/// Fast DDS reports a bad file only as a failed participant creation (and a log line); the
/// files are checked here first with OpenSSL so that the error says which file and why.

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace nextview::dds {

/// The files of one identity in a security folder.
struct SecurityFiles {
  std::filesystem::path identity_ca;
  std::filesystem::path identity_certificate;
  std::filesystem::path private_key;
  std::filesystem::path permissions_ca;
  std::filesystem::path governance;
  std::filesystem::path permissions;
};

/// The paths of `identity` in `dir` (see the layout above); nothing is read yet.
SecurityFiles SecurityFilesFor(const std::filesystem::path& dir, const std::string& identity);

/// Checks what Fast DDS will check, with messages that name the file: each file exists and
/// parses, the certificate chains to the identity CA and matches the private key, and the
/// governance and permissions documents carry a valid S/MIME signature of the permissions CA
/// (a tampered or foreign document fails here).
/// @throws DdsError naming the file and the reason.
void VerifySecurityFiles(const SecurityFiles& files);

/// The participant properties that turn on the builtin plugins with these files.
std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& files);

/// Sets SecurityProperties on `qos`.
void ApplySecurity(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace nextview::dds
