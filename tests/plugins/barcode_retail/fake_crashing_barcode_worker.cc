// fake_crashing_barcode_worker: reads one request the way the real worker does,
// then dies of SIGFPE, as a decoder library with a division by zero would.
#include <signal.h>

#include "worker_protocol.h"

int main() {
  if (checkout::barcode_retail::receive_request(3)) raise(SIGFPE);
  return 3;
}
