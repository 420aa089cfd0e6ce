#pragma once
// A CSV without quoted cells (what the tests' outputs hold) as rows of column name → cell.
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace wtsim::test {

inline std::vector<std::map<std::string, std::string>> csv_rows(const std::string& text) {
  std::istringstream in(text);
  std::string line, c;
  std::getline(in, line);
  std::vector<std::string> head;
  for (std::istringstream h(line); std::getline(h, c, ',');) head.push_back(c);
  std::vector<std::map<std::string, std::string>> out;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> r;
    std::istringstream l(line);
    for (const auto& h : head) r[h] = std::getline(l, c, ',') ? c : "";
    out.push_back(r);
  }
  return out;
}

}  // namespace wtsim::test
