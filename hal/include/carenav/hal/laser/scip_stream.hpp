#pragma once
// Splits a SCIP byte stream into replies (each ends with LF LF) across arbitrary
// TCP segmentation. Fixed buffer sized at construction; no allocation afterwards.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

namespace carenav::hal::laser {

class ScipStreamParser {
 public:
  /// `capacity` bounds one reply (a 1081-beam MD reply is about 3.4 kB). Not real-time safe.
  explicit ScipStreamParser(std::size_t capacity = 16384) : buf_(capacity) {}

  /// Appends `bytes` and calls on_reply(std::string_view) for every complete reply
  /// (bytes through its terminating empty line; the view is valid during the call).
  /// A reply that outgrows the buffer is dropped up to its terminator and counted
  /// in overflows(). Real-time safe.
  template <class OnReply>
  void feed(std::string_view bytes, OnReply&& on_reply) {
    while (!bytes.empty()) {
      if (end_ == buf_.size()) compact();
      if (end_ == buf_.size()) {  // one reply larger than the buffer: drop it
        if (!discarding_) ++overflows_;
        begin_ = end_ = scan_ = 0;
        discarding_ = true;
        prev_lf_ = false;
      }
      const std::size_t n = std::min(bytes.size(), buf_.size() - end_);
      std::memcpy(buf_.data() + end_, bytes.data(), n);
      end_ += n;
      bytes.remove_prefix(n);
      extract(on_reply);
    }
  }

  /// Forgets buffered bytes (new connection). Real-time safe.
  void clear() {
    begin_ = end_ = scan_ = 0;
    discarding_ = false;
    prev_lf_ = false;
  }
  std::size_t buffered() const { return end_ - begin_; }
  std::uint64_t overflows() const { return overflows_; }

 private:
  template <class OnReply>
  void extract(OnReply& on_reply) {
    for (; scan_ < end_; ++scan_) {
      const bool lf = buf_[scan_] == '\n';
      if (lf && scan_ == begin_) {  // stray LF between replies
        begin_ = scan_ + 1;
        continue;
      }
      if (lf && prev_lf_) {
        const std::size_t stop = scan_ + 1;
        if (!discarding_) on_reply(std::string_view(buf_.data() + begin_, stop - begin_));
        discarding_ = false;
        begin_ = stop;
        prev_lf_ = false;
        continue;
      }
      prev_lf_ = lf;
    }
    if (begin_ == end_) begin_ = end_ = scan_ = 0;
  }
  void compact() {
    if (begin_ == 0) return;
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    scan_ -= begin_;
    begin_ = 0;
  }

  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0, scan_ = 0;  ///< pending reply [begin_, end_), scanned up to scan_
  bool prev_lf_ = false;
  bool discarding_ = false;
  std::uint64_t overflows_ = 0;
};

}  // namespace carenav::hal::laser
