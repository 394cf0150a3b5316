#pragma once
// The mean and spread of a quantity over a study's realisations (seeds): the cells of the
// studies' tables (paper, pressure).
#include <cmath>
#include <string>
#include <vector>

namespace granwave {

struct Statistic {
  double mean = 0.0, std = 0.0;  // sample standard deviation (0 for one realisation)
  int count = 0;
  double sem() const { return count > 1 ? std / std::sqrt(static_cast<double>(count)) : 0.0; }  // standard error of the mean
};

// Of the values (NaN mean and std for none: "n/a" in the tables).
Statistic statistic(const std::vector<double>& values);
// A table cell: "mean ± std" with `digits` decimals ("mean" for one realisation, "n/a" for none).
std::string cell(const Statistic& s, int digits);
// The finite ones of `values` (a pick that failed is NaN).
std::vector<double> finite(std::vector<double> values);

}  // namespace granwave
