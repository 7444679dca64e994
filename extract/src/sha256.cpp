// SHA-256 for the ut_inputs table and the stable arc ids, through OpenSSL's libcrypto
// (Debian libssl-dev): a maintained implementation, and one that uses the CPU's SHA
// instructions where they exist (inputs of hundreds of MB are hashed on every run).
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <openssl/evp.h>

#include "urbantrench/extract/extract.hpp"

namespace ut {
namespace extract {

namespace {

struct MdCtxFree {
    void operator()(EVP_MD_CTX *c) const { EVP_MD_CTX_free(c); }
};
using MdCtx = std::unique_ptr<EVP_MD_CTX, MdCtxFree>;

MdCtx new_sha256() {
    MdCtx ctx(EVP_MD_CTX_new());
    if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
        throw Error("OpenSSL cannot start a SHA-256 digest");
    return ctx;
}

std::string hex_of(const unsigned char *digest, unsigned int n) {
    if (n != 32) throw Error("OpenSSL gave a SHA-256 digest of " + std::to_string(n) + " bytes");
    static const char hex[] = "0123456789abcdef";
    std::string out(64, '0');
    for (unsigned int i = 0; i < 32; ++i) {
        out[2 * i] = hex[digest[i] >> 4];
        out[2 * i + 1] = hex[digest[i] & 15];
    }
    return out;
}

}  // namespace

std::string sha256_hex(const std::string &bytes) {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    if (EVP_Digest(bytes.data(), bytes.size(), digest, &n, EVP_sha256(), nullptr) != 1)
        throw Error("OpenSSL cannot compute a SHA-256 digest");
    return hex_of(digest, n);
}

std::string sha256_file(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot read '" + path + "' to hash it");
    MdCtx ctx = new_sha256();
    std::vector<char> buf(1 << 20);
    while (in) {
        in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
        const std::streamsize n = in.gcount();
        if (n > 0 && EVP_DigestUpdate(ctx.get(), buf.data(), static_cast<size_t>(n)) != 1)
            throw Error("OpenSSL SHA-256 update failed");
    }
    if (in.bad()) throw Error("cannot read '" + path + "' to hash it (read error)");
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    if (EVP_DigestFinal_ex(ctx.get(), digest, &n) != 1) throw Error("OpenSSL cannot finish a SHA-256 digest");
    return hex_of(digest, n);
}

}  // namespace extract
}  // namespace ut
