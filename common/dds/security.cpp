#include "common/dds/security.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <memory>

#include "common/dds/participant.hpp"

namespace nextview::dds {
namespace fs = std::filesystem;
namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

/// The oldest queued OpenSSL error as text (and the queue cleared).
std::string OpenSslError() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "unknown OpenSSL error";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return text;
}

[[noreturn]] void Fail(const fs::path& file, const std::string& what) {
  throw DdsError("DDS Security: " + file.string() + ": " + what);
}

Bio OpenFile(const fs::path& file) {
  if (!fs::is_regular_file(file)) Fail(file, "no such file");
  Bio bio(BIO_new_file(file.c_str(), "r"));
  if (!bio) Fail(file, "cannot be read: " + OpenSslError());
  return bio;
}

X509Ptr ReadCertificate(const fs::path& file) {
  Bio bio = OpenFile(file);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) Fail(file, "not a PEM X.509 certificate (" + OpenSslError() + ")");
  return cert;
}

StorePtr StoreWith(X509* ca) {
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca) != 1) throw DdsError("DDS Security: OpenSSL: " + OpenSslError());
  return store;
}

/// The S/MIME document `file` is signed by `ca`, and the signed content is intact.
void VerifySigned(const fs::path& file, const fs::path& ca_file, X509* ca) {
  Bio bio = OpenFile(file);
  BIO* content_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(bio.get(), &content_raw));
  Bio content(content_raw);
  if (!p7) Fail(file, "not an S/MIME signed document (" + OpenSslError() + ")");
  StorePtr store = StoreWith(ca);
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    Fail(file, "its signature does not verify against the permissions CA " + ca_file.string() +
                   " (tampered, or signed by another CA): " + OpenSslError());
  }
}

}  // namespace

SecurityFiles SecurityFilesFor(const fs::path& dir, const std::string& identity) {
  const fs::path base = fs::absolute(dir);
  const fs::path id = base / "identities" / identity;
  return {base / "ca" / "identity_ca.cert.pem",    id / "cert.pem",         id / "key.pem",
          base / "ca" / "permissions_ca.cert.pem", base / "governance.p7s", id / "permissions.p7s"};
}

void VerifySecurityFiles(const SecurityFiles& files) {
  if (const fs::path dir = files.identity_certificate.parent_path(); !fs::is_directory(dir)) {
    throw DdsError("DDS Security: no identity '" + dir.filename().string() + "' in " +
                   dir.parent_path().parent_path().string() +
                   " (set dds.security_identity, or add it with deploy/security/make-pki.sh --identity)");
  }
  X509Ptr identity_ca = ReadCertificate(files.identity_ca);
  X509Ptr cert = ReadCertificate(files.identity_certificate);
  {
    StorePtr store = StoreWith(identity_ca.get());
    StoreCtxPtr ctx(X509_STORE_CTX_new());
    if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1)
      throw DdsError("DDS Security: OpenSSL: " + OpenSslError());
    if (X509_verify_cert(ctx.get()) != 1) {
      Fail(files.identity_certificate, std::string("not a valid certificate of the identity CA ") +
                                           files.identity_ca.string() + ": " +
                                           X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())));
    }
  }
  {
    Bio bio = OpenFile(files.private_key);
    KeyPtr key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!key) Fail(files.private_key, "not a PEM private key without passphrase (" + OpenSslError() + ")");
    if (X509_check_private_key(cert.get(), key.get()) != 1)
      Fail(files.private_key, "does not belong to the certificate " + files.identity_certificate.string());
  }
  X509Ptr permissions_ca = ReadCertificate(files.permissions_ca);
  VerifySigned(files.governance, files.permissions_ca, permissions_ca.get());
  VerifySigned(files.permissions, files.permissions_ca, permissions_ca.get());
}

std::vector<std::pair<std::string, std::string>> SecurityProperties(const SecurityFiles& files) {
  const auto uri = [](const fs::path& file) { return "file://" + file.string(); };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(files.identity_ca)},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(files.identity_certificate)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(files.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(files.permissions_ca)},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(files.governance)},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(files.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

void ApplySecurity(const SecurityFiles& files, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  for (const auto& [name, value] : SecurityProperties(files)) qos.properties().properties().emplace_back(name, value);
}

}  // namespace nextview::dds
