#include "plugin_host/worker_protocol.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

namespace checkout::host::wire {
namespace {

TEST(WorkerProtocol, Utf8ValidationRefusesWhatJsonCannotCarry) {
  EXPECT_TRUE(valid_utf8(""));
  EXPECT_TRUE(valid_utf8("EAN-13 \xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"));
  EXPECT_FALSE(valid_utf8("\xff\xfe"));
  EXPECT_FALSE(valid_utf8("\xc3\x28"));          // bad continuation
  EXPECT_FALSE(valid_utf8("caf\xc3"));           // truncated at the end
  EXPECT_FALSE(valid_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(valid_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
}

TEST(WorkerProtocol, FixedTextNeedsItsNul) {
  char field[4] = {'a', 'b', 'c', 'd'};
  EXPECT_FALSE(fixed_text(field, sizeof field).has_value());
  field[2] = '\0';
  EXPECT_EQ(*fixed_text(field, sizeof field), "ab");
}

TEST(WorkerProtocol, AMessageRoundTripsAndAShortOneIsRefused) {
  int fds[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
  Writer w(kRequestMagic, Op::plan, 7);
  w.str("hello").pod(uint32_t{42});
  w.set_seq(9);
  ASSERT_TRUE(send_message(fds[0], w.buffer()));
  std::vector<char> got;
  ASSERT_EQ(receive_message(fds[1], got, 1000), Received::message);
  Reader r(got.data(), got.size());
  const auto h = r.header();
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->seq, 9u);
  EXPECT_EQ(h->op, static_cast<uint32_t>(Op::plan));
  std::string s;
  uint32_t x = 0, more = 0;
  EXPECT_TRUE(r.str(s));
  EXPECT_EQ(s, "hello");
  EXPECT_TRUE(r.pod(x));
  EXPECT_EQ(x, 42u);
  EXPECT_FALSE(r.pod(more));  // nothing past the end
  ::close(fds[0]);
  EXPECT_EQ(receive_message(fds[1], got, 1000), Received::eof);
  ::close(fds[1]);
}

TEST(WorkerProtocol, AStringLongerThanTheMessageIsRefused) {
  Writer w(kReplyMagic, Op::read, 1);
  w.pod(uint32_t{1000});  // claims 1000 bytes, has none
  Reader r(w.buffer().data(), w.buffer().size());
  ASSERT_TRUE(r.header().has_value());
  std::string s;
  EXPECT_FALSE(r.str(s));
}

}  // namespace
}  // namespace checkout::host::wire
