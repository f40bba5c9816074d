#pragma once
// The statistics the experiment reports need: mean and sample standard deviation, and the
// paired t-test the paper uses for significance (two-sided p-value, Student's t from Boost.Math).
#include <cstddef>
#include <span>

namespace explica::stages::evaluate {

struct Summary {
  std::size_t n = 0;
  double mean = 0;
  double sd = 0;  // sample standard deviation (n - 1); 0 when n < 2
};

Summary summarize(std::span<const double> values);

struct PairedTTest {
  std::size_t n = 0;
  double mean_difference = 0;  // mean of a - b
  double t = 0;
  double p_value = 1;          // two-sided; 1 when undefined (n < 2), 0 when every difference is equal and non-zero
};

PairedTTest paired_t_test(std::span<const double> a, std::span<const double> b);

}  // namespace explica::stages::evaluate
