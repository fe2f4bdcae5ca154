// checkout-barcode-worker: decodes images sent over fd 3 (a stream socket) and
// replies with the raw reads. Runs the decoder libraries in their own process so
// that an abort (ZXing 1.4's assertion) or SIGFPE ends only this process; the
// host sees EOF, counts the crash and starts a new worker.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <exception>

#include "decoders.h"
#include "worker_protocol.h"

int main(int argc, char** argv) {
  using namespace checkout::barcode_retail;
  if (argc > 1 && std::strcmp(argv[1], "--help") == 0) {
    std::puts("checkout-barcode-worker: started by the barcode_retail plugin; speaks its protocol on fd 3");
    return 0;
  }
  constexpr int kFd = 3;
  while (auto req = receive_request(kFd)) {
    RawReads reads;
    try {
      reads = decode_with(req->decoder, req->view(), req->aligned);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "checkout-barcode-worker: decoder threw: %s\n", e.what());
    }
    if (!send_reply(kFd, reads)) return 1;
  }
  return 0;
}
