// SPDX-License-Identifier: Apache-2.0
// mobidock_promela: prints the Promela model of the docking protocol, generated from the
// transition table (docs/protocol_model.md).
//   mobidock_promela [--defect NAME] [--bound NAME=N]... [--also [--bound NAME=N]...]... [--out FILE]
//                                                   the model (with a planted defect, other bounds;
//                                                   --also adds a configuration, from the defaults)
//   mobidock_promela --list-properties              "name kind" per line
//   mobidock_promela --list-defects                 "defect property" per line
#include "promela_model.hpp"

#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  using namespace mobidock::protocol_model;
  std::string defect;
  std::string out;
  std::vector<ModelBounds> runs(1);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--list-properties") {
      for (const Property& p : properties()) std::cout << p.name << ' ' << p.kind << '\n';
      return 0;
    }
    if (a == "--list-defects") {
      for (const Defect& d : defects()) std::cout << d.name << ' ' << d.property << '\n';
      return 0;
    }
    if (a == "--bound" && i + 1 < argc) {
      std::string bound_error;
      if (!setBound(runs.back(), argv[++i], bound_error)) {
        std::cerr << "mobidock_promela: " << bound_error << '\n';
        return 2;
      }
      continue;
    }
    if (a == "--also") {
      runs.emplace_back();
      continue;
    }
    if ((a == "--defect" || a == "--out") && i + 1 < argc) {
      (a == "--defect" ? defect : out) = argv[++i];
      continue;
    }
    std::cerr << "usage: mobidock_promela [--defect NAME] [--bound NAME=N]... [--also [--bound NAME=N]...]... [--out FILE] | "
                 "--list-properties | --list-defects\n"
                 "unknown argument: "
              << a << '\n';
    return 2;
  }
  std::vector<Transition> rows;
  std::string error;
  if (!tableRows(defect, rows, error)) {
    std::cerr << "mobidock_promela: " << error << '\n';
    return 1;
  }
  std::string model;
  if (!writeModel(rows, runs, defect, model, error)) {
    std::cerr << "mobidock_promela: the table cannot be modelled: " << error << '\n';
    return 1;
  }
  if (out.empty()) {
    std::cout << model;
    return 0;
  }
  std::ofstream f(out);
  f << model;
  if (!f) {
    std::cerr << "mobidock_promela: cannot write " << out << '\n';
    return 1;
  }
  return 0;
}
