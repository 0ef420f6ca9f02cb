#include "digitus/trajectory/window_align.hpp"

namespace digitus::trajectory {

AlignStatus align_window(const double* window, int window_len, std::int64_t k0, std::int64_t k,
                         double* out, int out_len, std::int64_t max_age) noexcept {
  AlignStatus st;
  st.age = k - k0;
  if (window == nullptr || out == nullptr || window_len < 1 || out_len < 1) {
    st.set(AlignFlag::kInvalidArgument);
    return st;
  }
  if (window_stale(k0, k, max_age)) {
    st.set(AlignFlag::kStale);
  }
  if (st.age < 0) {
    st.set(AlignFlag::kAhead);
  }
  const std::int64_t last = window_len - 1;
  for (int i = 0; i < out_len; ++i) {
    std::int64_t j = st.age + i;
    if (j < 0) {
      j = 0;
    } else if (j > last) {
      j = last;
      st.set(AlignFlag::kHeldPastEnd);
    }
    out[i] = window[j];
  }
  return st;
}

}  // namespace digitus::trajectory
