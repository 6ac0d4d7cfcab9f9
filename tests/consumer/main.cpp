// Compiles against the installed headers only; see tests/consumer/run.sh.
#include <iostream>

#include "uvms/types.hpp"

int main() {
  const uvms::Vector6 twist = uvms::Vector6::Ones();
  std::cout << "uvms consumer OK: |twist| = " << twist.norm() << "\n";
  return twist.size() == 6 ? 0 : 1;
}
